#include "config/suggest.hpp"

#include <algorithm>
#include <cctype>

namespace gf::config {

int edit_distance(const std::string& a, const std::string& b) {
  const int n = int(a.size()), m = int(b.size());
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (int i = 0; i <= n; ++i) d[i][0] = i;
  for (int j = 0; j <= m; ++j) d[0][j] = j;
  for (int i = 1; i <= n; ++i) {
    for (int j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string last_part(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

}  // namespace

std::string closest_match(const std::string& word, const std::vector<std::string>& candidates) {
  // Long garbage is not a typo, and comparing it would cost |word| * |candidate| per candidate.
  if (word.empty() || word.size() > 200) return {};
  const std::string w = lower(word);
  // A typo costs about one edit per three characters; case differences are free.
  const int budget = std::max(1, std::min(3, int(word.size()) / 3));
  std::string best;
  int best_distance = budget + 1;
  for (const auto& c : candidates) {
    const int dist = edit_distance(w, lower(c));
    if (dist < best_distance) best = c, best_distance = dist;
  }
  if (!best.empty()) return best;
  // The right name in the wrong section ("nx" for "grid.nx"): suggest it when unique.
  for (const auto& c : candidates) {
    if (lower(last_part(c)) == lower(last_part(word))) {
      if (!best.empty()) return {};
      best = c;
    }
  }
  return best;
}

}  // namespace gf::config

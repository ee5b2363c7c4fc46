#pragma once
// "Did you mean ...?" for misspelt keys and choices.
#include <string>
#include <vector>

namespace gf::config {

// Edit distance counting a swap of neighbours as one edit (optimal string alignment).
int edit_distance(const std::string& a, const std::string& b);

// The candidate closest to word when it is close enough to be a plausible typo, else "".
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace gf::config

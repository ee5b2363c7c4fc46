#include "core/phase_timer.hpp"

#include <cstdio>

namespace gf {

PhaseTimers& PhaseTimers::global() {
  static PhaseTimers timers;
  return timers;
}

void PhaseTimers::report(std::ostream& os, double total_seconds) const {
  char line[160];
  double covered = 0;
  for (const auto& [name, s] : seconds_) {
    std::snprintf(line, sizeof line, "  %-28s %10.3f s  %5.1f %%\n", name.c_str(), s,
                  total_seconds > 0 ? 100 * s / total_seconds : 0.0);
    os << line;
    covered += s;
  }
  std::snprintf(line, sizeof line, "  %-28s %10.3f s  %5.1f %%\n", "(other)", total_seconds - covered,
                total_seconds > 0 ? 100 * (total_seconds - covered) / total_seconds : 0.0);
  os << line;
}

}  // namespace gf

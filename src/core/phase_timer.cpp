#include "core/phase_timer.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <utility>
#include <vector>

#include "core/errors.hpp"

namespace gf {

PhaseTimers& PhaseTimers::global() {
  static PhaseTimers timers;
  return timers;
}

void PhaseTimers::report(std::ostream& os, double total_seconds, long long steps) const {
  char line[200];
  double covered = 0;
  const auto share = [&](double s) { return total_seconds > 0 ? 100 * s / total_seconds : 0.0; };
  const auto per_step = [&](const std::string& name) {
    const auto it = launches_.find(name);
    return it == launches_.end() || steps <= 0 ? 0.0 : double(it->second) / double(steps);
  };
  const bool counted = !launches_.empty();
  for (const auto& [name, s] : seconds_) {
    std::snprintf(line, sizeof line, "  %-28s %10.3f s  %5.1f %%", name.c_str(), s, share(s));
    os << line;
    if (counted) {
      std::snprintf(line, sizeof line, "  %9.1f launches/step", per_step(name));
      os << line;
    }
    os << "\n";
    covered += s;
  }
  std::snprintf(line, sizeof line, "  %-28s %10.3f s  %5.1f %%", "(other)", total_seconds - covered,
                share(total_seconds - covered));
  os << line;
  if (counted) {
    long long total = 0;
    for (const auto& [name, n] : launches_) total += n;
    std::snprintf(line, sizeof line, "  %9.1f launches/step\n  kernel launches per step, all phases: %.1f",
                  per_step("(other)"), steps > 0 ? double(total) / double(steps) : 0.0);
    os << line << "\n  most launched kernels, per step:";
    std::vector<std::pair<long long, std::string>> top;
    for (const auto& [name, n] : kernels_) top.emplace_back(n, name);
    std::sort(top.begin(), top.end(), std::greater<>());
    if (top.size() > 12) top.resize(12);
    for (const auto& [n, name] : top) {
      std::snprintf(line, sizeof line, "\n    %9.1f  %s", steps > 0 ? double(n) / double(steps) : 0.0, name.c_str());
      os << line;
    }
  }
  os << "\n";
}

namespace {
void on_kernel_begin(const char* name, std::uint32_t, std::uint64_t*) { PhaseTimers::global().count_launch(name); }
}  // namespace

void count_kernel_launches() {
  if (Kokkos::Tools::profileLibraryLoaded())
    throw InputError("--count-kernels: a Kokkos tool library is loaded; its hooks count kernels already");
  Kokkos::Tools::Experimental::set_begin_parallel_for_callback(on_kernel_begin);
  Kokkos::Tools::Experimental::set_begin_parallel_reduce_callback(on_kernel_begin);
  Kokkos::Tools::Experimental::set_begin_parallel_scan_callback(on_kernel_begin);
}

void stop_counting_kernel_launches() {
  Kokkos::Tools::Experimental::set_begin_parallel_for_callback(nullptr);
  Kokkos::Tools::Experimental::set_begin_parallel_reduce_callback(nullptr);
  Kokkos::Tools::Experimental::set_begin_parallel_scan_callback(nullptr);
}

}  // namespace gf

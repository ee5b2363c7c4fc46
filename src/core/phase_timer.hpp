#pragma once
// Wall time split by phase. Each ScopedPhase is also a Kokkos::Profiling region, so Kokkos Tools
// (kernel timer, space-time stack) see the same phases without code changes.
#include <Kokkos_Core.hpp>

#include <chrono>
#include <map>
#include <ostream>
#include <string>

namespace gf {

class PhaseTimers {
 public:
  void add(const std::string& phase, double seconds) { seconds_[phase] += seconds; }
  const std::map<std::string, double>& seconds() const { return seconds_; }
  void report(std::ostream& os, double total_seconds) const;
  static PhaseTimers& global();

 private:
  std::map<std::string, double> seconds_;
};

class ScopedPhase {
 public:
  explicit ScopedPhase(const char* name) : name_(name), start_(std::chrono::steady_clock::now()) {
    Kokkos::Profiling::pushRegion(name);
  }
  ~ScopedPhase() {
    Kokkos::fence();  // kernels may be asynchronous on GPUs: time what they did, not their launch
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    PhaseTimers::global().add(name_, s);
    Kokkos::Profiling::popRegion();
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  const char* name_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace gf

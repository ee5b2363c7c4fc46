#pragma once
// Wall time and kernel launches split by phase. Each ScopedPhase is also a Kokkos::Profiling region,
// so Kokkos Tools (kernel timer, space-time stack) see the same phases without code changes.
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
  // Kernel launches, counted per innermost open phase once count_kernel_launches() is on.
  const std::map<std::string, long long>& launches() const { return launches_; }
  // Launches by kernel label, over all phases.
  const std::map<std::string, long long>& kernel_launches() const { return kernels_; }
  void count_launch(const char* kernel) {
    ++launches_[current_ ? current_ : "(other)"];
    ++kernels_[kernel];
  }
  // The phase now open; enter returns the one it replaces, for leave.
  const char* enter(const char* phase) {
    const char* outer = current_;
    current_ = phase;
    return outer;
  }
  void leave(const char* outer) { current_ = outer; }
  // Seconds and share of each phase; with launches counted also launches per step, and the most
  // launched kernels.
  void report(std::ostream& os, double total_seconds, long long steps) const;
  static PhaseTimers& global();

 private:
  std::map<std::string, double> seconds_;
  std::map<std::string, long long> launches_, kernels_;
  const char* current_ = nullptr;
};

// Counts every parallel_for, parallel_reduce and parallel_scan launch into PhaseTimers through
// Kokkos' tool hooks (granflow run --count-kernels). Off by default: with a hook set, Kokkos may
// fence after each launch on a GPU. Call after Kokkos is initialised; throws if a Kokkos tool
// library is loaded, whose hooks these would replace.
void count_kernel_launches();
// Removes the hooks count_kernel_launches() set; the counts stay.
void stop_counting_kernel_launches();

class ScopedPhase {
 public:
  explicit ScopedPhase(const char* name)
      : name_(name), outer_(PhaseTimers::global().enter(name)), start_(std::chrono::steady_clock::now()) {
    Kokkos::Profiling::pushRegion(name);
  }
  ~ScopedPhase() {
    Kokkos::fence();  // kernels may be asynchronous on GPUs: time what they did, not their launch
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    PhaseTimers::global().add(name_, s);
    PhaseTimers::global().leave(outer_);
    Kokkos::Profiling::popRegion();
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  const char* name_;
  const char* outer_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace gf

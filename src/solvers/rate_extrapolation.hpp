#pragma once
// Initial guesses for a step's implicit solve from what the implicit terms did in the last steps.
//
// A backward-Euler step takes the explicit state x* to x = x* + dt r; the rate r changes on the
// flow's time scale, far slower than the step when the step is the acoustic one (the tumbler's bed:
// ~100 steps per flow time). r extrapolated linearly from the last two steps starts CG with an
// error second order in dt instead of the whole correction dt r; the 24x24 tumbler's momentum solve
// then needs 15 iterations at a 10x tighter tolerance instead of 28 (docs/performance.md).
#include <string>

#include "kernels/types.hpp"

namespace gf {

class RateExtrapolation {
 public:
  RateExtrapolation() = default;
  RateExtrapolation(const std::string& name, int ncomp, int nk, int nj, int ni);

  // x += dt (2 r_last - r_before) on box; dt r_last when only one rate is known; nothing before.
  void add_guess(const Box& box, const Array4& x, Real dt) const;
  // Where the step being solved stores its rate (x - x*) / dt; commit() makes it the last rate.
  const Array4& next_rate() const { return before_; }
  void commit();
  // The history belongs to discarded steps (a rollback): the next guess is x* again.
  void forget() { known_ = 0; }

  // For checkpoints: the two rates (last, before) and how many of them are valid (0..2).
  int known() const { return known_; }
  const Array4& last_rate() const { return last_; }
  const Array4& rate_before() const { return before_; }
  void set_known(int n) { known_ = n < 0 ? 0 : (n > 2 ? 2 : n); }

 private:
  Array4 last_, before_;
  int known_ = 0;
};

}  // namespace gf

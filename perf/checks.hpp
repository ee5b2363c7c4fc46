#pragma once
// Untimed correctness gates of the benchmark binary, run once before any timing.
#include <string>

namespace gf::bench {

// Every loop pattern gives bit-identical dUdt to the fused MDRange kernel of src/, the fused RK
// stage equals flux_divergence + rk_combine bit for bit, and one SSP-RK2 step driven by the perf
// face-flux functor equals AdvectionScene::advance bit for bit. Empty string when all hold,
// otherwise what differed.
std::string check_patterns_agree();

}  // namespace gf::bench

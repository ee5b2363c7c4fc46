// libFuzzer target for the case-file layer: any bytes, as a case file or as a --set override,
// must give either valid Params or a gf::InputError. Anything else (another exception, a crash,
// a sanitizer report, a resolved case that does not read back identically) is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "config/params.hpp"
#include "core/errors.hpp"

namespace {

using gf::config::Params;
using gf::config::RawCase;
using gf::config::Schema;

const Schema& fuzz_schema() {
  static const Schema schema = [] {
    Schema s;
    s.real("cfl", 0.4, "CFL number").above(0.0).max(1.0);
    s.section("case", "what is run");
    s.string("case.name", "unnamed", "run name");
    s.choice("case.scene", "tumbler", {"tumbler", "haff"}, "scene");
    s.integer("grid.nx", 64, "cells in x").min(1);
    s.integer("grid.ny", 32, "cells in y").min(1).max(4096);
    s.real("grid.lx", 1.0, "domain length [m]").positive();
    s.real_list("physics.gravity", {0.0, -9.81}, 2, "gravity [m/s^2]");
    s.real_list("physics.sizes", {}, gf::config::kAnyLength, "grain sizes [m]");
    s.boolean("output.hdf5", true, "write snapshots");
    s.choice("flow.wall.kind", "noslip", {"noslip", "slip"}, "wall condition");
    return s;
  }();
  return schema;
}

const char* const kBaseCase = "cfl = 0.5\n[grid]\nnx = 8\n[case]\nname = \"base\"\n";

[[noreturn]] void bug(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_config: %s\n%s\n", what.c_str(), detail.c_str());
  std::abort();
}

// A valid Params must print as TOML that validates to the same values.
void check_round_trip(const Params& p) {
  const std::string text = p.to_toml();
  try {
    const Params q = Params::validate(fuzz_schema(), RawCase::from_string(text, "resolved", {}));
    if (!p.same_values(q)) bug("to_toml does not read back to the same values", text);
  } catch (const gf::InputError& e) {
    bug(std::string("to_toml output does not validate: ") + e.what(), text);
  }
}

void run(const std::string& text, const std::vector<std::string>& overrides) {
  try {
    const RawCase raw = RawCase::from_string(text, "fuzz.toml", overrides);
    static_cast<void>(raw.get_string("case.scene", "tumbler"));
    const Params p = Params::validate(fuzz_schema(), raw);
    try {
      p.fail("grid.nx", "cross-field check");
    } catch (const gf::InputError&) {
    }
    check_round_trip(p);
  } catch (const gf::InputError&) {
    // Bad input, reported as such: the expected outcome for most inputs.
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  run(bytes, {});                            // as a case file
  run(kBaseCase, {bytes});                   // as one override
  run(kBaseCase, {"case.name=" + bytes});    // as the value of a string key (bare or TOML)
  return 0;
}

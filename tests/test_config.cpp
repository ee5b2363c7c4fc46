// Case-file layer: parsing, overrides, validation messages (key + position), round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>

#include "config/params.hpp"
#include "config/suggest.hpp"
#include "core/errors.hpp"

namespace {

using gf::config::Params;
using gf::config::RawCase;
using gf::config::Schema;

Schema test_schema() {
  Schema s;
  s.real("cfl", 0.4, "CFL number").above(0.0).max(1.0);
  s.section("case", "what is run");
  s.string("case.name", "unnamed", "run name, used for the output folder");
  s.choice("case.scene", "tumbler", {"tumbler", "haff"}, "scene to run");
  s.integer("grid.nx", 64, "cells in x").min(1);
  s.integer("grid.ny", 32, "cells in y").min(1).max(4096);
  s.real("grid.lx", 1.0, "domain length [m]").positive();
  s.real_list("physics.gravity", {0.0, -9.81}, 2, "gravity vector [m/s^2]");
  s.real("physics.Phi0", 0.55, "random loose packing fraction").above(0.0).below(1.0);
  s.boolean("output.hdf5", true, "write HDF5 snapshots");
  s.choice("flow.viscous_stress", "symmetric", {"symmetric", "gradient"}, "form of div(tau)");
  s.choice("flow.wall.kind", "noslip", {"noslip", "slip"}, "wall condition\nfor the velocity");
  return s;
}

Params validate(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return Params::validate(test_schema(), RawCase::from_string(text, "case.toml", overrides));
}

// The message of the gf::InputError that f throws ("" and a test failure when it does not).
std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const gf::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a gf::InputError";
  return {};
}

int count_lines(const std::string& s) {
  return s.empty() ? 0 : 1 + int(std::count(s.begin(), s.end(), '\n'));
}

TEST(Config, GoodFileGivesValuesDefaultsAndPositions) {
  const std::string text =
      "cfl = 0.3\n"
      "[case]\n"
      "name = \"drum\"\n"
      "[grid]\n"
      "nx = 128\n"
      "lx = 2\n"  // an integer is a fine real
      "[physics]\n"
      "gravity = [0.5, -9.0]\n"
      "[flow.wall]\n"
      "kind = \"slip\"\n";
  const Params p = validate(text);
  EXPECT_EQ(p.real("cfl"), 0.3);
  EXPECT_EQ(p.str("case.name"), "drum");
  EXPECT_EQ(p.integer("grid.nx"), 128);
  EXPECT_EQ(p.real("grid.lx"), 2.0);
  EXPECT_EQ(p.real_list("physics.gravity"), (std::vector<double>{0.5, -9.0}));
  EXPECT_EQ(p.str("flow.wall.kind"), "slip");
  // Defaults fill what the file leaves out.
  EXPECT_EQ(p.integer("grid.ny"), 32);
  EXPECT_EQ(p.str("case.scene"), "tumbler");
  EXPECT_EQ(p.real("physics.Phi0"), 0.55);
  EXPECT_TRUE(p.boolean("output.hdf5"));
  EXPECT_EQ(p.str("flow.viscous_stress"), "symmetric");
  // Positions are those of the values.
  EXPECT_EQ(p.where("grid.nx").str(), "case.toml:5:6");
  EXPECT_EQ(p.where("cfl").str(), "case.toml:1:7");
  EXPECT_EQ(p.where("flow.wall.kind").str(), "case.toml:10:8");
  EXPECT_TRUE(p.where("grid.ny").is_default());
  EXPECT_EQ(p.where("grid.ny").str(), "(default)");
}

TEST(Config, EmptyCaseIsAllDefaults) {
  const Params p = validate("");
  for (const auto& spec : p.schema().specs()) {
    EXPECT_TRUE(p.value(spec.key) == spec.fallback) << spec.key;
    EXPECT_TRUE(p.where(spec.key).is_default()) << spec.key;
  }
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
  const auto msg = input_error([] { validate("cfl = 0.3\n[grid\nnx = 3\n"); });
  EXPECT_NE(msg.find("case.toml:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("TOML syntax error"), std::string::npos) << msg;
}

// toml++ 3.3 has undefined behaviour on some non-ASCII characters outside strings; the guard
// turns those into ordinary syntax errors while keeping UTF-8 in strings and comments.
TEST(Config, NonAsciiOnlyInStringsAndComments) {
  const Params p = validate("# Größe Φ\n[case]\nname = \"Φ § café\"\n");
  EXPECT_EQ(p.str("case.name"), "Φ § café");
  EXPECT_EQ(p.where("case.name").str(), "case.toml:3:8");
  EXPECT_EQ(input_error([] { validate("[physics]\nΦ0 = 0.5\n"); }),
            "case.toml:2:1: TOML syntax error: character U+03A6 is only allowed in strings and "
            "comments");
  EXPECT_EQ(input_error([] { validate("[physics]\nPhi0 = 0.5 §\n"); }),
            "case.toml:2:12: TOML syntax error: character U+00A7 is only allowed in strings and "
            "comments");
  const auto quoted = input_error([] { validate("[grid]\n\"n§\" = 1\n"); });
  EXPECT_NE(
      quoted.find("case.toml:2:3: TOML syntax error: character U+00A7 is not allowed in keys"),
      std::string::npos)
      << quoted;
  const auto continued = input_error([] { validate("[case]\nname = \"\"\"\\\n§\"\"\"\n"); });
  EXPECT_NE(continued.find("case.toml:3:1:"), std::string::npos) << continued;
  // Not UTF-8 at all: toml++ itself reports it.
  EXPECT_NE(input_error([] { validate("[case]\nname = \"\xff\"\n"); }).find("case.toml:2:"),
            std::string::npos);
}

TEST(Config, KeyGivenAsValueAndTableIsAnError) {
  const auto msg = input_error([] { validate("[grid]\nnx = 3\n[grid.nx]\na = 1\n"); });
  EXPECT_NE(msg.find("case.toml:3:"), std::string::npos) << msg;
}

TEST(Config, UnknownKeySuggestsTheClosest) {
  const auto msg = input_error([] { validate("[grid]\nnx = 8\nnxx = 3\n"); });
  EXPECT_EQ(msg, "case.toml:3:1: grid.nxx: unknown key (did you mean grid.nx?)");
  // A known name in the wrong section.
  const auto msg2 = input_error([] { validate("kind = \"slip\"\n"); });
  EXPECT_EQ(msg2, "case.toml:1:1: kind: unknown key (did you mean flow.wall.kind?)");
  // Nothing close: no suggestion.
  const auto msg3 = input_error([] { validate("[grid]\ncompletely_different = 1\n"); });
  EXPECT_EQ(msg3, "case.toml:2:1: grid.completely_different: unknown key");
}

TEST(Config, UnknownSectionIsReportedOnceNotPerKey) {
  const auto msg = input_error([] { validate("[gird]\nnx = 3\nny = 4\n"); });
  EXPECT_EQ(msg, "case.toml:1:2: gird: unknown section (did you mean grid?)");
}

TEST(Config, QuotedDottedKeyIsNotTheNestedKey) {
  const auto msg = input_error([] { validate("\"grid.nx\" = 3\n"); });
  EXPECT_NE(msg.find("\"grid.nx\": unknown key"), std::string::npos) << msg;
}

TEST(Config, WrongTypesNameKeyLineAndWhatWasGiven) {
  const auto msg = input_error([] {
    validate("[grid]\nnx = 2.5\nlx = \"abc\"\n[output]\nhdf5 = 1\n[physics]\ngravity = 3\n");
  });
  EXPECT_EQ(msg,
            "case.toml:2:6: grid.nx: expected an integer >= 1, got 2.5\n"
            "case.toml:3:6: grid.lx: expected a finite real number > 0.0, got \"abc\"\n"
            "case.toml:5:8: output.hdf5: expected true or false, got 1\n"
            "case.toml:7:11: physics.gravity: expected a list of 2 real numbers, got 3");
}

TEST(Config, OutOfRangeNamesBounds) {
  EXPECT_EQ(input_error([] { validate("[grid]\nnx = -3\n"); }),
            "case.toml:2:6: grid.nx: expected an integer >= 1, got -3");
  EXPECT_EQ(input_error([] { validate("[grid]\nny = 4097\n"); }),
            "case.toml:2:6: grid.ny: expected an integer in [1, 4096], got 4097");
  EXPECT_EQ(input_error([] { validate("[physics]\nPhi0 = 1.0\n"); }),
            "case.toml:2:8: physics.Phi0: expected a finite real number in (0.0, 1.0), got 1.0");
  EXPECT_EQ(input_error([] { validate("[grid]\nlx = 0\n"); }),
            "case.toml:2:6: grid.lx: expected a finite real number > 0.0, got 0.0");
  // The bounds themselves are accepted when inclusive.
  EXPECT_EQ(validate("cfl = 1\n[grid]\nny = 4096\nnx = 1\n").integer("grid.ny"), 4096);
}

TEST(Config, IntegerBeyond32BitsIsRejected) {
  const auto msg = input_error([] { validate("[grid]\nnx = 3000000000\n"); });
  EXPECT_NE(msg.find("grid.nx: expected an integer >= 1, got 3000000000, which does not fit"),
            std::string::npos)
      << msg;
}

TEST(Config, NanAndInfAreRejected) {
  EXPECT_EQ(input_error([] { validate("[grid]\nlx = nan\n"); }),
            "case.toml:2:6: grid.lx: expected a finite real number > 0.0, got nan");
  EXPECT_EQ(input_error([] { validate("cfl = inf\n"); }),
            "case.toml:1:7: cfl: expected a finite real number in (0.0, 1.0], got inf");
  EXPECT_EQ(input_error([] { validate("[physics]\ngravity = [0.0, -inf]\n"); }),
            "case.toml:2:17: physics.gravity[1]: expected a finite real number, got -inf");
}

TEST(Config, ListElementsMustBeNumbersOfTheRightCount) {
  EXPECT_EQ(input_error([] { validate("[physics]\ngravity = [0.0, \"down\"]\n"); }),
            "case.toml:2:17: physics.gravity[1]: expected a finite real number, got \"down\"");
  EXPECT_EQ(input_error([] { validate("[physics]\ngravity = [0.0, -9.81, 0.0]\n"); }),
            "case.toml:2:11: physics.gravity: expected a list of 2 real numbers, got a list of 3");
  EXPECT_EQ(validate("[physics]\ngravity = [1, -2]\n").real_list("physics.gravity"),
            (std::vector<double>{1.0, -2.0}));
}

TEST(Config, BadChoiceListsChoicesAndSuggests) {
  EXPECT_EQ(input_error([] { validate("[flow]\nviscous_stress = \"gradiant\"\n"); }),
            "case.toml:2:18: flow.viscous_stress: expected one of \"symmetric\", \"gradient\", "
            "got \"gradiant\" (did you mean \"gradient\"?)");
}

TEST(Config, TableWhereValueExpectedAndValueWhereSectionExpected) {
  EXPECT_EQ(input_error([] { validate("[grid.nx]\na = 1\n"); }),
            "case.toml:1:1: grid.nx: expected an integer >= 1, got a table");
  EXPECT_EQ(input_error([] { validate("grid = 3\n"); }),
            "case.toml:1:8: grid: expected a table (a section of the case), got 3");
}

TEST(Config, AllErrorsReportedOnePerLineInFileOrder) {
  const auto msg = input_error([] {
    validate("cfl = 2\n[grid]\nnx = 0\nnyy = 3\n[flow]\nviscous_stress = \"x\"\n");
  });
  ASSERT_EQ(count_lines(msg), 4) << msg;
  const auto l1 = msg.find("case.toml:1:7: cfl:");
  const auto l3 = msg.find("case.toml:3:6: grid.nx:");
  const auto l4 = msg.find("case.toml:4:1: grid.nyy: unknown key (did you mean grid.ny?)");
  const auto l6 = msg.find("case.toml:6:18: flow.viscous_stress:");
  ASSERT_NE(l1, std::string::npos) << msg;
  ASSERT_NE(l3, std::string::npos) << msg;
  ASSERT_NE(l4, std::string::npos) << msg;
  ASSERT_NE(l6, std::string::npos) << msg;
  EXPECT_LT(l1, l3);
  EXPECT_LT(l3, l4);
  EXPECT_LT(l4, l6);
}

TEST(Config, OverrideWinsOverFileAndNamesItself) {
  const Params p = validate("[grid]\nnx = 16\n", {"grid.nx=128", "case.name=\"x y\""});
  EXPECT_EQ(p.integer("grid.nx"), 128);
  EXPECT_EQ(p.where("grid.nx").str(), "--set #1 (grid.nx=128)");
  EXPECT_EQ(p.str("case.name"), "x y");
  // Later overrides win over earlier ones.
  EXPECT_EQ(validate("", {"grid.nx=2", "grid.nx = 3"}).integer("grid.nx"), 3);
  // An inline table sets several keys at once.
  const Params q = validate("", {"grid={nx = 5, lx = 0.5}"});
  EXPECT_EQ(q.integer("grid.nx"), 5);
  EXPECT_EQ(q.real("grid.lx"), 0.5);
  // A list.
  EXPECT_EQ(validate("", {"physics.gravity=[0, -1.5]"}).real_list("physics.gravity"),
            (std::vector<double>{0.0, -1.5}));
}

TEST(Config, OverrideTakesUnquotedTextForStringKeysOnly) {
  const Params p =
      validate("", {"flow.viscous_stress=gradient", "case.name=2024", "case.scene=haff"});
  EXPECT_EQ(p.str("flow.viscous_stress"), "gradient");
  EXPECT_EQ(p.str("case.name"), "2024");
  EXPECT_EQ(p.str("case.scene"), "haff");
  EXPECT_EQ(input_error([] { validate("", {"grid.nx=abc"}); }),
            "--set #1 (grid.nx=abc): grid.nx: expected an integer >= 1, got abc");
  EXPECT_EQ(input_error([] { validate("", {"flow.viscous_stress=gradiant"}); }),
            "--set #1 (flow.viscous_stress=gradiant): flow.viscous_stress: expected one of "
            "\"symmetric\", \"gradient\", got \"gradiant\" (did you mean \"gradient\"?)");
}

TEST(Config, OverrideReplacesConflictingEntriesOfTheFile) {
  // A file value standing where the override needs a table goes away, as TOML would have it.
  EXPECT_EQ(input_error([] { validate("[grid]\nnx = 4\n", {"grid=3"}); }),
            "--set #1 (grid=3): grid: expected a table (a section of the case), got 3");
  EXPECT_EQ(validate("[grid.nx]\na = 1\n", {"grid.nx=7"}).integer("grid.nx"), 7);
}

TEST(Config, MalformedOverridesAreAllNamed) {
  const auto msg = input_error([] {
    validate("", {"grid.nx", "=3", "grid..nx=3", "grid.nx=", "grid.nx=\"open", "grid.nx=1\nb=2"});
  });
  ASSERT_EQ(count_lines(msg), 6) << msg;
  EXPECT_NE(msg.find("--set #1 (grid.nx): expected section.key=value"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--set #2 (=3): missing key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--set #3 (grid..nx=3): 'grid..nx' is not a dotted key"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("--set #4 (grid.nx=): grid.nx: missing value"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--set #5 (grid.nx=\"open): grid.nx: the value is not a TOML value"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("--set #6 (grid.nx=1?b=2): grid.nx:"), std::string::npos) << msg;
}

TEST(Config, OverrideOfUnknownKeyIsNamed) {
  EXPECT_EQ(input_error([] { validate("", {"grid.nz=3"}); }),
            "--set #1 (grid.nz=3): grid.nz: unknown key (did you mean grid.nx?)");
}

TEST(Config, GetStringReadsBeforeTheSchemaIsKnown) {
  const RawCase raw = RawCase::from_string("[case]\nscene = \"haff\"\n", "case.toml", {});
  EXPECT_EQ(raw.get_string("case.scene", "tumbler"), "haff");
  EXPECT_EQ(raw.get_string("case.name", "fallback"), "fallback");
  const RawCase over = RawCase::from_string("[case]\nscene = \"haff\"\n", "c", {"case.scene=drum"});
  EXPECT_EQ(over.get_string("case.scene", "tumbler"), "drum");
  // Not a string: the fallback (validation reports the type later).
  EXPECT_EQ(RawCase::from_string("case.scene = 3\n", "c", {}).get_string("case.scene", "t"), "t");
}

TEST(Config, FailNamesKeyAndPosition) {
  const Params p = validate("[physics]\nPhi0 = 0.7\n");
  EXPECT_EQ(input_error([&] { p.fail("physics.Phi0", "must be below Phimax = 0.6"); }),
            "case.toml:2:8: physics.Phi0: must be below Phimax = 0.6");
  EXPECT_EQ(input_error([&] { p.fail("grid.nx", "must be even"); }),
            "(default): grid.nx: must be even");
}

TEST(Config, ToTomlRoundTripsEveryKey) {
  const Params p = validate(
      "cfl = 0.1\n[grid]\nlx = 1e-300\nny = 7\n[physics]\ngravity = [0.30000000000000004, -0.0]\n"
      "Phi0 = 0.123456789012345678\n[output]\nhdf5 = false\n",
      {"case.name=\"quo\\\"te \\\\ back\\nslash \\u00e9 \\u0001\"", "flow.wall.kind=slip"});
  const std::string text = p.to_toml();
  const Params q = Params::validate(test_schema(), RawCase::from_string(text, "resolved.toml", {}));
  EXPECT_TRUE(p.same_values(q)) << text;
  EXPECT_EQ(q.str("case.name"), "quo\"te \\ back\nslash \xc3\xa9 \x01");
  EXPECT_EQ(q.real("physics.Phi0"), 0.123456789012345678);
  EXPECT_EQ(q.real("grid.lx"), 1e-300);
  EXPECT_TRUE(std::signbit(q.real_list("physics.gravity")[1]));
  // Every key was written, defaults included, so none of them is a default on re-reading.
  for (const auto& spec : q.schema().specs())
    EXPECT_EQ(q.where(spec.key).source, "resolved.toml") << spec.key << "\n" << text;
  // Docs become comments; sections become tables.
  EXPECT_NE(text.find("# cells in x\nnx = 64\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# what is run\n[case]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("# wall condition\n# for the velocity\nkind = \"slip\"\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("[flow.wall]"), std::string::npos) << text;
  EXPECT_NE(text.find("lx = 1e-300\n"), std::string::npos) << text;
}

TEST(Config, FromFileNamesThePath) {
  const std::string path = testing::TempDir() + "granflow_config_test.toml";
  {
    std::ofstream out(path);
    out << "[grid]\nnx = 8\nny = 0\n";
  }
  const auto msg = input_error(
      [&] { Params::validate(test_schema(), RawCase::from_file(path, {"grid.nx=9"})); });
  EXPECT_EQ(msg, path + ":3:6: grid.ny: expected an integer in [1, 4096], got 0");
  std::remove(path.c_str());
  const auto missing = input_error([&] { RawCase::from_file(path, {}); });
  EXPECT_NE(missing.find(path), std::string::npos) << missing;
}

TEST(ConfigSchema, DeclarationMistakesAreLogicErrors) {
  Schema s;
  s.integer("grid.nx", 8, "");
  EXPECT_THROW(s.integer("grid.nx", 8, ""), std::logic_error);          // twice
  EXPECT_THROW(s.integer("grid", 8, ""), std::logic_error);             // a section already
  EXPECT_THROW(s.integer("grid.nx.a", 8, ""), std::logic_error);        // below a key
  EXPECT_THROW(s.integer("bad key", 8, ""), std::logic_error);          // not a bare key
  EXPECT_THROW(s.integer("n", 0, "").min(1), std::logic_error);         // default out of bounds
  EXPECT_THROW(s.choice("c", "x", {"a", "b"}, ""), std::logic_error);   // default not a choice
  EXPECT_THROW(s.real("r", std::nan(""), ""), std::logic_error);        // NaN default
  EXPECT_THROW(s.real_list("l", {1.0}, 2, ""), std::logic_error);       // wrong default length
  EXPECT_THROW(s.string("s", "", "").min(0.0), std::logic_error);       // bound on a string
}

TEST(ConfigSuggest, EditDistanceCountsTranspositionsAsOne) {
  EXPECT_EQ(gf::config::edit_distance("kitten", "sitting"), 3);
  EXPECT_EQ(gf::config::edit_distance("gird", "grid"), 1);
  EXPECT_EQ(gf::config::edit_distance("", "abc"), 3);
  EXPECT_EQ(gf::config::closest_match("gird", {"grid", "physics"}), "grid");
  EXPECT_EQ(gf::config::closest_match("xyz", {"grid", "physics"}), "");
}

}  // namespace

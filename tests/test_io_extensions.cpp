// io extensions for checkpoints: text attributes (the embedded case) read back exactly and apart
// from the numeric ones; metadata-only reads give names and shapes without values.
#include <gtest/gtest.h>

#include "binary_runner.hpp"
#include "core/errors.hpp"
#include "io/snapshot.hpp"

namespace {

using gf::test::TempDirTest;
namespace fs = std::filesystem;

gf::io::Snapshot two_field_snapshot() {
  gf::io::Snapshot s;
  s.grid.nx = 3;
  s.grid.ny = 2;
  s.time = 0.125;
  s.step = 9;
  s.fields = {{"Phi", 1, {1, 2, 3, 4, 5, 6}}, {"Phi_u", 2, {1, 2, 3, 4, 5, 6, -1, -2, -3, -4, -5, -6}}};
  s.attributes = {{"loop_next_output", 0.25}};
  return s;
}

class IoExtensionsTest : public TempDirTest {};

}  // namespace

TEST_F(IoExtensionsTest, TextAttributesRoundTripExactly) {
  gf::io::Snapshot s = two_field_snapshot();
  const std::string toml = "[case]\nname = \"a \\\"quoted\\\" run\"\n# caf\xc3\xa9, tabs\t and\r\nlines\n";
  s.text_attributes = {{"case_toml", toml}, {"empty", ""}};
  const std::string path = (dir_ / "t.h5").string();
  gf::io::write_snapshot(path, s);
  const gf::io::Snapshot r = gf::io::read_snapshot(path);
  ASSERT_EQ(r.text_attributes.size(), 2u);
  EXPECT_EQ(r.text_attributes[0].first, "case_toml");
  EXPECT_EQ(r.text_attributes[0].second, toml);
  EXPECT_EQ(r.text_attributes[1].second, "");
  ASSERT_EQ(r.attributes.size(), 1u);  // text attributes are not read as numbers
  EXPECT_EQ(r.attributes[0].second, 0.25);
}

TEST_F(IoExtensionsTest, TextAttributeNamesAreCheckedLikeNumericOnes) {
  gf::io::Snapshot s = two_field_snapshot();
  s.text_attributes = {{"loop_next_output", "clash"}};
  EXPECT_THROW(gf::io::write_snapshot((dir_ / "a.h5").string(), s), gf::IoError);
  s.text_attributes = {{"time", "reserved"}};
  EXPECT_THROW(gf::io::write_snapshot((dir_ / "b.h5").string(), s), gf::IoError);
  s.text_attributes = {{"nul", std::string("a\0b", 3)}};
  EXPECT_THROW(gf::io::write_snapshot((dir_ / "c.h5").string(), s), gf::IoError);
  EXPECT_TRUE(fs::is_empty(dir_));  // nothing created, not even a temporary
}

TEST_F(IoExtensionsTest, MetadataReadHasNamesAndShapesWithoutValues) {
  const std::string path = (dir_ / "m.h5").string();
  gf::io::write_snapshot(path, two_field_snapshot());
  const gf::io::Snapshot m = gf::io::read_snapshot_metadata(path);
  EXPECT_EQ(m.time, 0.125);
  EXPECT_EQ(m.step, 9);
  EXPECT_EQ(m.grid.nx, 3);
  EXPECT_EQ(m.grid.ny, 2);
  ASSERT_EQ(m.fields.size(), 2u);
  EXPECT_EQ(m.fields[0].name, "Phi");
  EXPECT_EQ(m.fields[0].ncomp, 1);
  EXPECT_EQ(m.fields[1].name, "Phi_u");
  EXPECT_EQ(m.fields[1].ncomp, 2);
  EXPECT_TRUE(m.fields[0].data.empty());
  EXPECT_TRUE(m.fields[1].data.empty());
}

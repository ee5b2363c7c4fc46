// Output layer: HDF5 snapshot layout read back with the raw C API, XDMF series checked against the
// files it names, history.csv rows and restarts, atomic writes that never leave half files.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"
#include "io/history.hpp"
#include "io/snapshot.hpp"
#include "io/xdmf_series.hpp"
#include "xml_lite.hpp"

namespace fs = std::filesystem;
using gf::io::FieldData;
using gf::io::GridInfo;
using gf::io::Snapshot;

namespace {

// A fresh folder per test, removed afterwards.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("granflow_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    for (const auto& entry : fs::recursive_directory_iterator(dir_, ec))
      fs::permissions(entry.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// Values that identify their cell and component, so any transposition shows.
double tag(int c, int k, int j, int i) { return 1000.0 * c + 100.0 * k + 10.0 * j + i + 0.25; }

Snapshot make_snapshot(int nx, int ny, int nz, double time, long long step) {
  Snapshot s;
  s.grid = GridInfo{nx, ny, nz, -1.0, 0.5, 2.0, 0.25, 0.5, 0.125};
  s.time = time;
  s.step = step;
  const auto field = [&](const std::string& name, int ncomp, double scale) {
    FieldData f{name, ncomp, {}};
    for (int c = 0; c < ncomp; ++c)
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
          for (int i = 0; i < nx; ++i) f.data.push_back(scale * tag(c, k, j, i));
    return f;
  };
  s.fields = {field("Phi", 1, 1.0), field("u", 2, -1.0), field("T", 1, time + 1.0)};
  s.attributes = {{"mass", 1.25}, {"Phimax_ref", 0.632}};
  return s;
}

// Raw HDF5 reading helpers for the tests (independent of read_snapshot).
struct RawDataset {
  std::vector<hsize_t> dims;
  std::vector<double> values;
  bool is_float64 = false;
};

RawDataset raw_dataset(hid_t file, const char* name) {
  RawDataset r;
  const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  if (d < 0) return r;
  const hid_t space = H5Dget_space(d);
  r.dims.resize(H5Sget_simple_extent_ndims(space));
  H5Sget_simple_extent_dims(space, r.dims.data(), nullptr);
  const hid_t type = H5Dget_type(d);
  r.is_float64 = H5Tget_class(type) == H5T_FLOAT && H5Tget_size(type) == 8;
  r.values.resize(H5Sget_simple_extent_npoints(space));
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, r.values.data());
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  return r;
}

std::vector<double> raw_attribute(hid_t loc, const char* name, H5T_class_t* cls = nullptr,
                                  size_t* size = nullptr) {
  const hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
  if (a < 0) return {};
  const hid_t space = H5Aget_space(a);
  std::vector<double> v(H5Sget_simple_extent_npoints(space));
  const hid_t type = H5Aget_type(a);
  if (cls) *cls = H5Tget_class(type);
  if (size) *size = H5Tget_size(type);
  H5Aread(a, H5T_NATIVE_DOUBLE, v.data());
  H5Tclose(type);
  H5Sclose(space);
  H5Aclose(a);
  return v;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::vector<std::string> words(const std::string& text) {
  std::istringstream is(text);
  std::vector<std::string> out;
  for (std::string w; is >> w;) out.push_back(w);
  return out;
}

}  // namespace

TEST_F(IoTest, SnapshotLayoutReadWithRawHdf5) {
  const int nx = 5, ny = 4, nz = 3;
  const Snapshot s = make_snapshot(nx, ny, nz, 0.75, 42);
  const std::string path = file("snap.h5");
  gf::io::write_snapshot(path, s);
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);

  const RawDataset phi = raw_dataset(f, "Phi");
  ASSERT_EQ(phi.dims, (std::vector<hsize_t>{nz, ny, nx}));
  EXPECT_TRUE(phi.is_float64);
  const RawDataset temp = raw_dataset(f, "T");
  ASSERT_EQ(temp.dims, (std::vector<hsize_t>{nz, ny, nx}));
  const RawDataset u = raw_dataset(f, "u");
  ASSERT_EQ(u.dims, (std::vector<hsize_t>{nz, ny, nx, 3}));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const size_t cell = (size_t(k) * ny + j) * nx + i;
        EXPECT_EQ(phi.values[cell], tag(0, k, j, i));
        EXPECT_EQ(temp.values[cell], 1.75 * tag(0, k, j, i));
        EXPECT_EQ(u.values[3 * cell + 0], -tag(0, k, j, i));
        EXPECT_EQ(u.values[3 * cell + 1], -tag(1, k, j, i));
        EXPECT_EQ(u.values[3 * cell + 2], 0.0);  // padding of a 2-component vector
      }
  {
    const hid_t d = H5Dopen2(f, "u", H5P_DEFAULT);
    EXPECT_EQ(raw_attribute(d, "ncomp"), std::vector<double>{2.0});
    H5Dclose(d);
  }

  const RawDataset x = raw_dataset(f, "x"), y = raw_dataset(f, "y"), z = raw_dataset(f, "z");
  ASSERT_EQ(x.dims, std::vector<hsize_t>{nx});
  ASSERT_EQ(y.dims, std::vector<hsize_t>{ny});
  ASSERT_EQ(z.dims, std::vector<hsize_t>{nz});
  for (int i = 0; i < nx; ++i) EXPECT_DOUBLE_EQ(x.values[i], -1.0 + 0.25 * (i + 0.5));
  for (int j = 0; j < ny; ++j) EXPECT_DOUBLE_EQ(y.values[j], 0.5 + 0.5 * (j + 0.5));
  for (int k = 0; k < nz; ++k) EXPECT_DOUBLE_EQ(z.values[k], 2.0 + 0.125 * (k + 0.5));

  H5T_class_t cls{};
  size_t size = 0;
  EXPECT_EQ(raw_attribute(f, "time", &cls, &size), std::vector<double>{0.75});
  EXPECT_TRUE(cls == H5T_FLOAT && size == 8);
  EXPECT_EQ(raw_attribute(f, "step", &cls, &size), std::vector<double>{42.0});
  EXPECT_TRUE(cls == H5T_INTEGER && size == 8);
  EXPECT_EQ(raw_attribute(f, "origin"), (std::vector<double>{-1.0, 0.5, 2.0}));
  EXPECT_EQ(raw_attribute(f, "spacing"), (std::vector<double>{0.25, 0.5, 0.125}));
  EXPECT_EQ(raw_attribute(f, "dims"), (std::vector<double>{nx, ny, nz}));
  EXPECT_EQ(raw_attribute(f, "mass"), std::vector<double>{1.25});
  EXPECT_EQ(raw_attribute(f, "Phimax_ref"), std::vector<double>{0.632});
  EXPECT_EQ(H5Fclose(f), 0);
}

TEST_F(IoTest, SnapshotRoundTripKeepsEverything) {
  for (const int nz : {1, 2}) {  // 2D (one cell layer) and 3D
    Snapshot s = make_snapshot(3, 2, nz, 1.0 / 3.0, 1LL << 40);
    FieldData u3{"u3", 3, {}};
    for (int c = 0; c < 3; ++c)
      for (int n = 0; n < 3 * 2 * nz; ++n) u3.data.push_back(std::sqrt(2.0) * (c + 1) + n);
    s.fields.push_back(u3);
    const std::string path = file("round" + std::to_string(nz) + ".h5");
    gf::io::write_snapshot(path, s);
    const Snapshot r = gf::io::read_snapshot(path);

    EXPECT_EQ(r.time, s.time);
    EXPECT_EQ(r.step, s.step);
    EXPECT_EQ(r.grid.nx, 3);
    EXPECT_EQ(r.grid.ny, 2);
    EXPECT_EQ(r.grid.nz, nz);
    EXPECT_EQ(r.grid.x0, s.grid.x0);
    EXPECT_EQ(r.grid.y0, s.grid.y0);
    EXPECT_EQ(r.grid.z0, s.grid.z0);
    EXPECT_EQ(r.grid.dx, s.grid.dx);
    EXPECT_EQ(r.grid.dy, s.grid.dy);
    EXPECT_EQ(r.grid.dz, s.grid.dz);
    EXPECT_EQ(r.attributes, s.attributes);  // same order as written
    ASSERT_EQ(r.fields.size(), s.fields.size());
    for (size_t n = 0; n < s.fields.size(); ++n) {
      EXPECT_EQ(r.fields[n].name, s.fields[n].name);
      EXPECT_EQ(r.fields[n].ncomp, s.fields[n].ncomp);
      EXPECT_EQ(r.fields[n].data, s.fields[n].data);  // bitwise equal
    }
    ASSERT_NE(r.find("u"), nullptr);
    EXPECT_EQ(r.find("nonexistent"), nullptr);
  }
}

TEST_F(IoTest, SnapshotRejectsInconsistentContentsBeforeWriting) {
  Snapshot s = make_snapshot(3, 2, 1, 0.0, 0);
  s.fields[0].data.pop_back();
  EXPECT_THROW(gf::io::write_snapshot(file("bad.h5"), s), gf::IoError);
  s = make_snapshot(3, 2, 1, 0.0, 0);
  s.fields[1].name = "Phi";  // duplicate
  EXPECT_THROW(gf::io::write_snapshot(file("bad.h5"), s), gf::IoError);
  s = make_snapshot(3, 2, 1, 0.0, 0);
  s.attributes.emplace_back("time", 1.0);  // reserved
  EXPECT_THROW(gf::io::write_snapshot(file("bad.h5"), s), gf::IoError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(IoTest, ReadingMissingOrForeignFileThrows) {
  EXPECT_THROW(gf::io::read_snapshot(file("missing.h5")), gf::IoError);
  gf::io::write_text_atomic(file("not_hdf5.h5"), "plain text\n");
  EXPECT_THROW(gf::io::read_snapshot(file("not_hdf5.h5")), gf::IoError);
}

TEST_F(IoTest, WriteIntoMissingFolderThrowsAndLeavesNothing) {
  const std::string path = file("no/such/folder/snap.h5");
  const Snapshot s = make_snapshot(2, 2, 1, 0.0, 0);
  try {
    gf::io::write_snapshot(path, s);
    FAIL() << "expected gf::IoError";
  } catch (const gf::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_THROW(gf::io::write_text_atomic(path + ".xdmf", "x"), gf::IoError);
  EXPECT_TRUE(fs::is_empty(dir_));
  // A "folder" that is a regular file fails the same way (and works for root, unlike chmod).
  gf::io::write_text_atomic(file("plain"), "x");
  EXPECT_THROW(gf::io::write_snapshot(file("plain/snap.h5"), s), gf::IoError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(IoTest, WriteIntoReadOnlyFolderThrowsAndLeavesNothing) {
  const fs::path ro = dir_ / "readonly";
  fs::create_directory(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec, fs::perm_options::replace);
  if (::access(ro.c_str(), W_OK) == 0)  // root ignores permission bits
    GTEST_SKIP() << "folder stays writable for this user (root?), cannot test read-only";
  EXPECT_THROW(gf::io::write_snapshot((ro / "snap.h5").string(), make_snapshot(2, 2, 1, 0, 0)),
               gf::IoError);
  EXPECT_THROW(gf::io::write_text_atomic((ro / "a.txt").string(), "x"), gf::IoError);
  EXPECT_TRUE(fs::is_empty(ro));
}

TEST_F(IoTest, FailedWriteKeepsPreviousSnapshotIntact) {
  const std::string path = file("snap.h5");
  const Snapshot old_snapshot = make_snapshot(3, 3, 1, 0.5, 5);
  gf::io::write_snapshot(path, old_snapshot);
  fs::create_directory(path + ".tmp");  // the temporary file cannot be created
  try {
    gf::io::write_snapshot(path, make_snapshot(3, 3, 1, 0.75, 6));
    FAIL() << "expected gf::IoError";
  } catch (const gf::IoError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("Is a directory"), std::string::npos) << msg;  // the system's reason is named
  }
  EXPECT_TRUE(fs::is_directory(path + ".tmp"));  // not ours to delete
  const Snapshot r = gf::io::read_snapshot(path);
  EXPECT_EQ(r.time, 0.5);
  EXPECT_EQ(r.step, 5);
  EXPECT_EQ(r.find("T")->data, old_snapshot.find("T")->data);
}

TEST_F(IoTest, AtomicTextWriteReplacesWholeFile) {
  const std::string path = file("a.txt");
  gf::io::write_text_atomic(path, "first version, longer than the second\n");
  gf::io::write_text_atomic(path, "second\n");
  EXPECT_EQ(slurp(path), "second\n");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::create_directory(path + ".tmp");
  EXPECT_THROW(gf::io::write_text_atomic(path, "third\n"), gf::IoError);
  EXPECT_EQ(slurp(path), "second\n");
}

// Checks every Uniform grid of the series against the HDF5 file it names: the datasets exist and
// have the dimensions the XML states; Time increases; the mesh has one node more than cells.
TEST_F(IoTest, XdmfSeriesMatchesTheHdf5Files) {
  gf::io::XdmfSeries series(dir_.string(), "tumbler");
  const int nx = 6, ny = 4;
  const double times[] = {0.0, 0.5, 1.25};
  for (int n = 0; n < 3; ++n) {
    const std::string name = "snap_" + std::to_string(n) + ".h5";
    const Snapshot s = make_snapshot(nx, ny, 1, times[n], 10 * n);
    gf::io::write_snapshot(file(name), s);
    series.add(name, s);
  }
  EXPECT_EQ(series.path(), file("tumbler.xdmf"));
  EXPECT_FALSE(fs::exists(series.path() + ".tmp"));
  const std::string text = slurp(series.path());
  EXPECT_EQ(text, series.xml());
  const gf::test::XmlNode root = gf::test::parse_xml(text);  // throws if malformed

  ASSERT_EQ(root.name, "Xdmf");
  ASSERT_EQ(root.all("Domain").size(), 1u);
  const auto collections = root.all("Domain")[0]->all("Grid");
  ASSERT_EQ(collections.size(), 1u);
  const gf::test::XmlNode& temporal = *collections[0];
  EXPECT_EQ(temporal.attrs.at("GridType"), "Collection");
  EXPECT_EQ(temporal.attrs.at("CollectionType"), "Temporal");
  const auto grids = temporal.all("Grid");
  ASSERT_EQ(grids.size(), 3u);

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  double last_time = -1;
  int checked_datasets = 0;
  for (const gf::test::XmlNode* g : grids) {
    EXPECT_EQ(g->attrs.at("GridType"), "Uniform");
    ASSERT_EQ(g->all("Time").size(), 1u);
    const double t = std::stod(g->all("Time")[0]->attrs.at("Value"));
    EXPECT_GT(t, last_time);
    last_time = t;
    const auto* topo = g->all("Topology").at(0);
    EXPECT_EQ(topo->attrs.at("TopologyType"), "3DCoRectMesh");
    EXPECT_EQ(words(topo->attrs.at("Dimensions")), (std::vector<std::string>{"2", "5", "7"}));
    const auto* geo = g->all("Geometry").at(0);
    EXPECT_EQ(geo->attrs.at("GeometryType"), "ORIGIN_DXDYDZ");
    const auto items = geo->all("DataItem");
    ASSERT_EQ(items.size(), 2u);
    EXPECT_EQ(words(items[0]->text), (std::vector<std::string>{"2", "0.5", "-1"}));  // z y x
    EXPECT_EQ(words(items[1]->text), (std::vector<std::string>{"0.125", "0.5", "0.25"}));

    const auto attributes = g->all("Attribute");
    ASSERT_EQ(attributes.size(), 3u);
    for (const gf::test::XmlNode* a : attributes) {
      EXPECT_EQ(a->attrs.at("Center"), "Cell");
      const gf::test::XmlNode* item = a->all("DataItem").at(0);
      EXPECT_EQ(item->attrs.at("Format"), "HDF");
      const std::string ref = words(item->text).at(0);
      const size_t colon = ref.find(":/");
      ASSERT_NE(colon, std::string::npos) << ref;
      const std::string h5 = file(ref.substr(0, colon)), dataset = ref.substr(colon + 2);
      EXPECT_EQ(dataset, a->attrs.at("Name"));
      const hid_t f = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      ASSERT_GE(f, 0) << h5;
      const RawDataset d = raw_dataset(f, dataset.c_str());
      H5Fclose(f);
      std::vector<std::string> dims;
      for (const hsize_t n : d.dims) dims.push_back(std::to_string(n));
      EXPECT_EQ(words(item->attrs.at("Dimensions")), dims) << ref;
      EXPECT_EQ(a->attrs.at("AttributeType"), dims.size() == 4 ? "Vector" : "Scalar") << ref;
      ++checked_datasets;
    }
  }
  EXPECT_EQ(checked_datasets, 9);
}

TEST_F(IoTest, XdmfSeriesRestartDropsLaterTimesAndEscapesNames) {
  gf::io::XdmfSeries series(dir_.string(), "a&b");
  Snapshot s = make_snapshot(2, 2, 1, 0.0, 0);
  s.fields[0].name = "c<1>";
  for (const double t : {0.0, 1.0, 2.0}) {
    s.time = t;
    series.add("s.h5", s);
  }
  s.time = 1.0;  // restart from t = 1 rewrites that time
  series.add("s.h5", s);
  EXPECT_EQ(series.size(), 2);
  const gf::test::XmlNode root = gf::test::parse_xml(slurp(file("a&b.xdmf")));
  const auto& temporal = *root.all("Domain")[0]->all("Grid")[0];
  EXPECT_EQ(temporal.attrs.at("Name"), "a&b");
  const auto grids = temporal.all("Grid");
  ASSERT_EQ(grids.size(), 2u);
  EXPECT_EQ(grids[1]->all("Time")[0]->attrs.at("Value"), "1");
  EXPECT_EQ(grids[0]->all("Attribute")[0]->attrs.at("Name"), "c<1>");
}

TEST_F(IoTest, HistoryWritesHeaderAndExactRows) {
  const std::string path = file("history.csv");
  {
    gf::io::History h(path, {"time", "mass", "energy"});
    EXPECT_EQ(slurp(path), "time,mass,energy\n");  // the header is on disk before any row
    h.row({0.0, 1.0, 0.5});
    h.row({0.1, 1.0 / 3.0, -2.5e-300});
    EXPECT_EQ(slurp(path), "time,mass,energy\n0,1,0.5\n0.1,0.3333333333333333,-2.5e-300\n");
    EXPECT_THROW(h.row({1.0, 2.0}), gf::IoError);
  }
  EXPECT_EQ(std::strtod("0.3333333333333333", nullptr), 1.0 / 3.0);  // shortest form round-trips
  gf::io::History fresh(path, {"time", "mass", "energy"});  // a new run replaces the old file
  EXPECT_EQ(slurp(path), "time,mass,energy\n");
  EXPECT_THROW(gf::io::History(path, {"time", "a,b"}), gf::IoError);
}

TEST_F(IoTest, HistoryResumeTruncatesRowsAfterRestartTime) {
  const std::string path = file("history.csv");
  {
    gf::io::History h(path, {"step", "time", "mass"});
    for (int n = 0; n < 5; ++n) h.row({double(n), 0.1 * n, 1.0});
  }
  std::FILE* f = std::fopen(path.c_str(), "ab");  // a killed run's half-written row
  std::fputs("5,0.5,0.99", f);
  std::fclose(f);

  {
    gf::io::History h(path, {"step", "time", "mass"}, 0.2);  // restart from the t = 0.2 checkpoint
    EXPECT_EQ(slurp(path), "step,time,mass\n0,0,1\n1,0.1,1\n2,0.2,1\n");
    h.row({3, 0.3, 0.75});
  }
  EXPECT_EQ(slurp(path), "step,time,mass\n0,0,1\n1,0.1,1\n2,0.2,1\n3,0.3,0.75\n");

  {  // the partial line alone (no newline) is dropped too
    std::FILE* g = std::fopen(path.c_str(), "ab");
    std::fputs("4,0.4", g);
    std::fclose(g);
    gf::io::History h(path, {"step", "time", "mass"}, 10.0);
  }
  EXPECT_EQ(slurp(path), "step,time,mass\n0,0,1\n1,0.1,1\n2,0.2,1\n3,0.3,0.75\n");

  EXPECT_THROW(gf::io::History(path, {"step", "time", "energy"}, 0.2), gf::IoError);
  { gf::io::History no_time(file("no_time.csv"), {"step", "mass"}); }
  EXPECT_THROW(gf::io::History(file("no_time.csv"), {"step", "mass"}, 0.2), gf::IoError);
  EXPECT_EQ(slurp(path), "step,time,mass\n0,0,1\n1,0.1,1\n2,0.2,1\n3,0.3,0.75\n");

  gf::io::History started(file("new.csv"), {"time", "mass"}, 1.0);  // nothing to resume
  EXPECT_EQ(slurp(file("new.csv")), "time,mass\n");
}

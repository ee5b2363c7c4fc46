#pragma once
// One output time of a run as plain host data, and its HDF5 file.
//
// HDF5 layout (a contract: tests, restart and python scripts read it):
//   /<field>           float64 (nz, ny, nx) for a scalar field,
//                      float64 (nz, ny, nx, 3) for a vector field (ncomp 2 or 3; missing components
//                      are zero because ParaView wants 3-vectors); the dataset attribute `ncomp`
//                      keeps the original component count.
//   /x, /y, /z         float64 cell-centre coordinates, sizes nx, ny, nz.
//   root attributes    time (float64), step (int64), origin (float64[3], x y z: lower corner of the
//                      interior), spacing (float64[3], dx dy dz), dims (int64[3], nx ny nz), then the
//                      snapshot's extra attributes as float64 scalars and its text attributes as
//                      fixed-length, null-terminated strings (e.g. the resolved case of a checkpoint).
#include <string>
#include <utility>
#include <vector>

namespace gf::io {

// Interior cells only. 2D runs have nz = 1 and dz = dx (one cell layer of a 3D mesh).
struct GridInfo {
  int nx = 0, ny = 0, nz = 1;
  double x0 = 0, y0 = 0, z0 = 0;  // lower corner of cell (0, 0, 0)
  double dx = 1, dy = 1, dz = 1;

  long long cells() const { return static_cast<long long>(nx) * ny * nz; }
};

// Layout (comp, k, j, i) over interior cells, i fastest: size ncomp * nz * ny * nx.
struct FieldData {
  std::string name;
  int ncomp = 1;
  std::vector<double> data;
};

struct Snapshot {
  GridInfo grid;
  double time = 0;
  long long step = 0;
  std::vector<FieldData> fields;
  std::vector<std::pair<std::string, double>> attributes;
  std::vector<std::pair<std::string, std::string>> text_attributes;

  // The field of that name, or nullptr.
  const FieldData* find(const std::string& name) const;
};

// Writes `path` atomically (via "<path>.tmp" + rename). Throws gf::IoError naming the path and the
// HDF5 failure; on failure the final name keeps its previous content and no tmp file is left.
// Bad contents (wrong data size, ncomp outside 1..3, duplicate or reserved names) also throw
// gf::IoError, before anything is created.
void write_snapshot(const std::string& path, const Snapshot& snapshot);

// Reads back everything write_snapshot wrote (fields in written order, original ncomp).
// Throws gf::IoError if the file is missing, unreadable or does not follow the layout.
Snapshot read_snapshot(const std::string& path);

// Like read_snapshot but without the field values (fields keep name and ncomp, data stays empty):
// what an XDMF series needs to list a snapshot again, at a fraction of the cost.
Snapshot read_snapshot_metadata(const std::string& path);

}  // namespace gf::io

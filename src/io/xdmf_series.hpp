#pragma once
// The XDMF time series that makes a folder of snapshots one animated dataset in ParaView/VisIt.
// Each snapshot is a Uniform grid (3DCoRectMesh, cell-centred attributes read from the HDF5 file)
// in a Temporal collection; 2D runs are one cell layer of a 3D mesh.
#include <string>
#include <utility>
#include <vector>

#include "io/snapshot.hpp"

namespace gf::io {

class XdmfSeries {
 public:
  // The series file is <dir>/<case_name>.xdmf; it is written on the first add().
  XdmfSeries(std::string dir, std::string case_name);

  // Registers a snapshot already written to <dir>/<h5_filename_relative> and rewrites the series
  // atomically, so the file on disk is always a valid document. Only the metadata of `meta` is
  // used (grid, time, step, field names and ncomp; field data may be empty). A time not later than
  // the last entry first drops every entry at or after that time (a restart rewriting those times).
  void add(const std::string& h5_filename_relative, const Snapshot& meta);
  // The same without rewriting the file: for listing a restarted run's earlier snapshots again,
  // followed by one write().
  void add_without_writing(const std::string& h5_filename_relative, const Snapshot& meta);

  // Writes the series file atomically. Throws gf::IoError.
  void write() const;

  // The XML document as written.
  std::string xml() const;
  std::string path() const;
  int size() const { return static_cast<int>(entries_.size()); }

 private:
  struct Entry {
    std::string h5_file;
    double time;
    long long step;
    GridInfo grid;
    std::vector<std::pair<std::string, int>> fields;  // name, ncomp
  };
  std::string dir_;
  std::string case_name_;
  std::vector<Entry> entries_;
};

}  // namespace gf::io

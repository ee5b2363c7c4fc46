#include "io/xdmf_series.hpp"

#include <algorithm>
#include <sstream>

#include "io/atomic_file.hpp"
#include "io/text_format.hpp"

namespace gf::io {

XdmfSeries::XdmfSeries(std::string dir, std::string case_name)
    : dir_(std::move(dir)), case_name_(std::move(case_name)) {}

std::string XdmfSeries::path() const {
  return (dir_.empty() ? std::string() : dir_ + "/") + case_name_ + ".xdmf";
}

void XdmfSeries::add(const std::string& h5_filename_relative, const Snapshot& meta) {
  add_without_writing(h5_filename_relative, meta);
  write();
}

void XdmfSeries::add_without_writing(const std::string& h5_filename_relative, const Snapshot& meta) {
  entries_.erase(std::find_if(entries_.begin(), entries_.end(),
                              [&](const Entry& e) { return e.time >= meta.time; }),
                 entries_.end());
  Entry e{h5_filename_relative, meta.time, meta.step, meta.grid, {}};
  for (const FieldData& f : meta.fields) e.fields.emplace_back(f.name, f.ncomp);
  entries_.push_back(std::move(e));
}

namespace {

// XDMF lists array dimensions slowest first: z y x (matching the HDF5 datasets' shapes).
std::string zyx_counts(long long z, long long y, long long x) {
  return std::to_string(z) + " " + std::to_string(y) + " " + std::to_string(x);
}
std::string zyx_reals(double z, double y, double x) {
  return format_double(z) + " " + format_double(y) + " " + format_double(x);
}

}  // namespace

std::string XdmfSeries::xml() const {
  std::ostringstream os;
  os << "<?xml version=\"1.0\" ?>\n"
     << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
     << "<Xdmf Version=\"3.0\">\n"
     << "  <Domain>\n"
     << "    <Grid Name=\"" << xml_escape(case_name_)
     << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Entry& e : entries_) {
    const GridInfo& g = e.grid;
    const std::string cells = zyx_counts(g.nz, g.ny, g.nx);
    os << "      <Grid Name=\"step_" << e.step << "\" GridType=\"Uniform\">\n"
       << "        <Time Value=\"" << format_double(e.time) << "\"/>\n"
       << "        <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\""
       << zyx_counts(g.nz + 1LL, g.ny + 1LL, g.nx + 1LL) << "\"/>\n"
       << "        <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
       << "          <DataItem Name=\"Origin\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
          "Format=\"XML\">" << zyx_reals(g.z0, g.y0, g.x0) << "</DataItem>\n"
       << "          <DataItem Name=\"Spacing\" Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" "
          "Format=\"XML\">" << zyx_reals(g.dz, g.dy, g.dx) << "</DataItem>\n"
       << "        </Geometry>\n";
    for (const auto& [name, ncomp] : e.fields) {
      const bool vector = ncomp > 1;
      os << "        <Attribute Name=\"" << xml_escape(name) << "\" AttributeType=\""
         << (vector ? "Vector" : "Scalar") << "\" Center=\"Cell\">\n"
         << "          <DataItem Dimensions=\"" << cells << (vector ? " 3" : "")
         << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
         << xml_escape(e.h5_file) << ":/" << xml_escape(name) << "</DataItem>\n"
         << "        </Attribute>\n";
    }
    os << "      </Grid>\n";
  }
  os << "    </Grid>\n"
     << "  </Domain>\n"
     << "</Xdmf>\n";
  return os.str();
}

void XdmfSeries::write() const { write_text_atomic(path(), xml()); }

}  // namespace gf::io

// XDMF 3 index of the HDF5 fields, so ParaView and VisIt open a run as a time series: a temporal
// collection of uniform grids, each a 2DCoRectMesh (ORIGIN_DXDY geometry) with cell-centred
// scalar attributes that point into the HDF5 file. XDMF lists array dimensions slowest first, so
// the topology is "ny+1 nx+1" nodes, the cell data "ny nx", and origin and spacing are (y, x).
#include <charconv>
#include <cstdio>
#include <sstream>

#include "output/output_internal.hpp"

namespace mesoshock::output {
namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Shortest text that reads back as the same double, for times and spacings.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string xdmf_document(const std::string& h5_file_name,
                          const std::vector<FieldSnapshot>& snapshots) {
  std::ostringstream x;
  const std::string file = xml_escape(h5_file_name);
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
    << "  <Domain>\n"
    << "    <Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t k = 0; k < snapshots.size(); ++k) {
    const FieldSnapshot& s = snapshots[k];
    char group[32];
    std::snprintf(group, sizeof group, "%04zu", k);
    const std::string cells = std::to_string(s.ny) + " " + std::to_string(s.nx);
    const std::string nodes = std::to_string(s.ny + 1) + " " + std::to_string(s.nx + 1);
    x << "      <Grid Name=\"" << group << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << num(s.time_s) << "\"/>\n"
      << "        <Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << nodes << "\"/>\n"
      << "        <Geometry GeometryType=\"ORIGIN_DXDY\">\n"
      << "          <DataItem Name=\"Origin\" Dimensions=\"2\" NumberType=\"Float\" "
         "Precision=\"8\" Format=\"XML\">0 0</DataItem>\n"
      << "          <DataItem Name=\"Spacing\" Dimensions=\"2\" NumberType=\"Float\" "
         "Precision=\"8\" Format=\"XML\">"
      << num(s.dy) << " " << num(s.dx) << "</DataItem>\n"
      << "        </Geometry>\n";
    for (const std::string& name : s.names) {
      const std::string n = xml_escape(name);
      x << "        <Attribute Name=\"" << n << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "          <DataItem Dimensions=\"" << cells
        << "\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">" << file << ":/fields/" << group
        << "/" << n << "</DataItem>\n"
        << "        </Attribute>\n";
    }
    x << "      </Grid>\n";
  }
  x << "    </Grid>\n"
    << "  </Domain>\n"
    << "</Xdmf>\n";
  return x.str();
}

}  // namespace mesoshock::output

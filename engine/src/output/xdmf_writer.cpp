// XDMF 3 index of the HDF5 fields, as ParaView, VisIt and meshio read it: an unstructured grid
// of quadrilaterals with XY geometry (/mesh of the HDF5 file), so every reader puts the field in
// the XY plane (a 2DCoRectMesh lands in ParaView's YZ plane, and meshio reads no structured
// grid), and cell-centred scalars from the flat /xdmf views (one value per cell, as meshio
// wants them). One snapshot is one uniform grid, what meshio.read takes; several are a temporal
// collection (a movie in ParaView; meshio.xdmf.TimeSeriesReader). Without snapshots, an empty
// domain.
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
  const bool series = snapshots.size() > 1;
  x << "<?xml version=\"1.0\" ?>\n"
    << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n"
    << "  <Domain>\n";
  if (series)
    x << "    <Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  const std::string in = series ? "      " : "    ";
  for (size_t k = 0; k < snapshots.size(); ++k) {
    const FieldSnapshot& s = snapshots[k];
    char group[32];
    std::snprintf(group, sizeof group, "%04zu", k);
    const std::string cells = std::to_string(static_cast<long long>(s.nx) * s.ny);
    const std::string nodes = std::to_string(static_cast<long long>(s.nx + 1) * (s.ny + 1));
    x << in << "<Grid Name=\"" << (series ? group : "fields") << "\" GridType=\"Uniform\">\n";
    // meshio.read refuses a Time element in a lone grid; its time is /fields/0000's time_s.
    if (series) x << in << "  <Time Value=\"" << num(s.time_s) << "\"/>\n";
    x << in << "  <Topology TopologyType=\"Quadrilateral\" NumberOfElements=\"" << cells << "\">\n"
      << in << "    <DataItem Dimensions=\"" << cells
      << " 4\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" << file
      << ":/mesh/quads</DataItem>\n"
      << in << "  </Topology>\n"
      << in << "  <Geometry GeometryType=\"XY\">\n"
      << in << "    <DataItem Dimensions=\"" << nodes
      << " 2\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file
      << ":/mesh/xy</DataItem>\n"
      << in << "  </Geometry>\n";
    for (const std::string& name : s.names) {
      const std::string n = xml_escape(name);
      x << in << "  <Attribute Name=\"" << n << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << in << "    <DataItem Dimensions=\"" << cells
        << "\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">" << file << ":/xdmf/" << group
        << "/" << n << "</DataItem>\n"
        << in << "  </Attribute>\n";
    }
    x << in << "</Grid>\n";
  }
  if (series) x << "    </Grid>\n";
  x << "  </Domain>\n"
    << "</Xdmf>\n";
  return x.str();
}

}  // namespace mesoshock::output

#include "io/xdmf.h"

#include <sstream>

namespace ohm {

namespace {
void data_item(std::ostringstream& s, const std::string& h5_name, const std::string& dataset,
               std::size_t rows, int columns, bool integer, int bytes, const char* indent) {
  s << indent << "<DataItem Dimensions=\"" << rows;
  if (columns > 1) s << " " << columns;
  s << "\" NumberType=\"" << (integer ? "Int" : "Float") << "\" Precision=\"" << bytes
    << "\" Format=\"HDF\">" << h5_name << ":" << dataset << "</DataItem>\n";
}

void attributes(std::ostringstream& s, const std::string& h5_name, const std::vector<XdmfField>& fields,
                std::size_t rows, const char* center) {
  for (const XdmfField& f : fields) {
    s << "      <Attribute Name=\"" << f.name << "\" AttributeType=\""
      << (f.components == 3 ? "Vector" : "Scalar") << "\" Center=\"" << center << "\">\n";
    data_item(s, h5_name, f.dataset, rows, f.components, f.integer, f.bytes, "        ");
    s << "      </Attribute>\n";
  }
}
}  // namespace

namespace {
void element_grid(std::ostringstream& s, const std::string& h5_name, const XdmfGrid& g, const std::string& name,
                  const char* indent) {
  const std::string in = std::string(indent) + "  ";
  s << indent << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << in << "<Time Value=\"" << g.time << "\"/>\n"
    << in << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << g.element_count
    << "\" NodesPerElement=\"1\"/>\n"
    << in << "<Geometry GeometryType=\"XYZ\">\n";
  data_item(s, h5_name, "/elements/position", g.element_count, 3, false, 8, (in + "  ").c_str());
  s << in << "</Geometry>\n";
  attributes(s, h5_name, g.element_fields, g.element_count, "Node");
  s << indent << "</Grid>\n";
}

void bond_grid(std::ostringstream& s, const std::string& h5_name, const XdmfGrid& g, const std::string& name,
               const char* indent) {
  const std::string in = std::string(indent) + "  ";
  s << indent << "<Grid Name=\"" << name << "\" GridType=\"Uniform\">\n"
    << in << "<Time Value=\"" << g.time << "\"/>\n"
    << in << "<Topology TopologyType=\"Polyline\" NumberOfElements=\"" << g.bond_count
    << "\" NodesPerElement=\"2\">\n";
  data_item(s, h5_name, "/bonds/pairs", g.bond_count, 2, true, 8, (in + "  ").c_str());
  s << in << "</Topology>\n" << in << "<Geometry GeometryType=\"XYZ\">\n";
  data_item(s, h5_name, "/elements/position", g.element_count, 3, false, 8, (in + "  ").c_str());
  s << in << "</Geometry>\n";
  attributes(s, h5_name, g.bond_fields, g.bond_count, "Cell");
  s << indent << "</Grid>\n";
}
}  // namespace

std::string xdmf_document(const std::string& h5_name, const XdmfGrid& g) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
  // Elements: one vertex per element; bonds: one segment per bond.
  element_grid(s, h5_name, g, "elements", "    ");
  bond_grid(s, h5_name, g, "bonds", "    ");
  s << "  </Domain>\n</Xdmf>\n";
  return s.str();
}

std::string xdmf_time_series(const std::string& h5_name, const std::vector<XdmfGrid>& steps) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
  s << "    <Grid Name=\"elements\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < steps.size(); ++k) element_grid(s, h5_name, steps[k], "step " + std::to_string(k), "      ");
  s << "    </Grid>\n";
  s << "    <Grid Name=\"bonds\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < steps.size(); ++k) bond_grid(s, h5_name, steps[k], "step " + std::to_string(k), "      ");
  s << "    </Grid>\n";
  s << "  </Domain>\n</Xdmf>\n";
  return s.str();
}

}  // namespace ohm

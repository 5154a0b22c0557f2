#pragma once
// XDMF 3 descriptions of state files, so that ParaView (Xdmf3 reader) opens
// the elements as points carrying their fields, and the bonds as lines.
#include <string>
#include <vector>

namespace ohm {

struct XdmfField {
  std::string name;     // shown in ParaView
  std::string dataset;  // path in the HDF5 file
  bool integer = false;
  int bytes = 8;        // precision
  int components = 1;   // 1 = scalar, 3 = vector
};

struct XdmfGrid {
  std::size_t element_count = 0, bond_count = 0;
  double time = 0.0;
  std::vector<XdmfField> element_fields, bond_fields;
};

// The XML text for one state (h5_name: the HDF5 file's name as the XDMF file
// refers to it, normally its base name, both files side by side).
std::string xdmf_document(const std::string& h5_name, const XdmfGrid& grid);

// A time series: one grid per output step, as temporal collections of
// elements and of bonds (ParaView's time controls then play it).
std::string xdmf_time_series(const std::string& h5_name, const std::vector<XdmfGrid>& steps);

}  // namespace ohm

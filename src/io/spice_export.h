#pragma once
// A scene's resistor network as a SPICE netlist (io/spice_netlist.h), with
// the map back to elements and bonds so that ngspice's answer can be laid
// beside ohmdem's.
//
// Names: node e<i> is element i (0-based), node 0 is ground; resistor r<b>
// is bond b, written from e<first> to e<second>. A bond with an EMF gets an
// internal node m<b>: vemf<b> from e<first> (minus) to m<b> (plus) and r<b>
// from m<b> to e<second>, so that the current is c (u_first - u_second + emf)
// as in ohmdem. An imposed potential is one source per element,
// vset<k>_e<i> from e<i> to ground (k: the condition), so the current of
// every element of an electrode stays readable; an imposed current is one
// source per element, iset<k>_e<i> from ground into e<i>, of I / n each.
// Floating elements (dropped by the solve) are left out.
//
// With a region (a window of a larger domain), the netlist holds the bonds
// with an end in the region; their other ends, the cut nodes, are pinned by
// vcut_e<j> to ohmdem's potentials, so the window's interior is a Dirichlet
// problem whose answer must be ohmdem's.
#include <string>
#include <vector>

#include "io/spice_netlist.h"
#include "scene/scene.h"

namespace ohm {

struct SpiceRegion {
  std::vector<index_t> elements;  // sorted
  std::string origin;             // for the header ("select()")
};

struct SceneNetlist {
  Netlist netlist;
  std::vector<index_t> node_element;   // per node: its element, -1 for ground and internal nodes
  std::vector<char> interior;          // per node: 1 if its potential is ohmdem's unknown or imposed (not a pin)
  std::vector<index_t> resistor_bond;  // per resistor: its bond
};

// The network of the scene's last solve (the scene is solved first if it
// has not been), where the domain and the fields are whole: on one rank, or
// on rank 0 inside export_scene_spice. Throws InputError if the scene has no
// electric model or a region that selects nothing or no bond.
SceneNetlist scene_netlist(Scene& s, const SpiceRegion* region = nullptr);

// ohm.export_spice: the netlist of the scene's last solve (solved first if
// it has not been) written to `path` as a deck whose .control block writes
// NAME.raw beside it when ngspice runs in its folder (cd there; ngspice -b
// NAME.cir). Collective under mpirun: the fields are gathered to rank 0,
// which holds the whole domain, builds the deck and writes it.
void export_scene_spice(Scene& s, const std::string& path, const SpiceRegion* region = nullptr);

// Writes the netlist whole or not at all (io/atomic_file.h); the deck's
// .control block writes its results to data_file when that is not empty.
void write_spice_file(const Netlist& n, const std::string& path, const SpiceDeck& deck = {});

}  // namespace ohm

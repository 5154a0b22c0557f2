#pragma once
// Domains that several test files build: the paper's validation cylinder
// (r = 1 mm, l = 5 mm, resistivity of AISI 304L) packed by ohm.pack, a
// simple-cubic block whose networks are known by hand, and the notched
// cylinder in two materials (the MPI tests' too).
#include <memory>

#include "geometry/box.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "geometry/torus.h"
#include "packing/compaction.h"
#include "packing/lattice.h"

namespace ohm::test {

inline PackParameters paper_cylinder_parameters(std::size_t count, std::uint64_t seed = 1) {
  PackParameters p;
  p.shape = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  p.count = count;
  p.seed = seed;
  p.material.resistivity = 0.73e-6;
  p.progress = false;
  return p;
}

inline Domain packed_cylinder(std::size_t count, std::uint64_t seed = 1) {
  return pack(paper_cylinder_parameters(count, seed)).domain;
}

// nx x ny x nz elements of spacing s, one material of resistivity rho.
inline Domain cubic_block(int nx, int ny, int nz, double s = 1e-4, double rho = 1e-6) {
  LatticeParameters p;
  p.spacing = s;
  p.shape = std::make_shared<Box>(Vec3::Zero(), Vec3(nx * s, ny * s, nz * s));
  p.material.resistivity = rho;
  return make_lattice(p);
}

// The notched cylinder of DESIGN 2.2 filled with an FCC lattice (degrees 3
// to 12 at its irregular boundary), its half x > 0 ten times more resistive
// and ten times less conductive of heat.
inline Domain notched_two_materials(double spacing) {
  LatticeParameters p;
  auto cylinder = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  auto torus = std::make_shared<Torus>(Vec3(0, 0, 2.5e-3), 2, 1e-3, 0.5e-3);
  p.shape = std::make_shared<Difference>(cylinder, torus);
  p.spacing = spacing;
  p.arrangement = Arrangement::fcc;
  p.material.resistivity = 0.73e-6;
  p.material.density = 7900;
  p.material.specific_heat = 500;
  p.material.conductivity = 15;
  Domain d = make_lattice(p);
  Material harder = d.materials[0];
  harder.name = "harder";
  harder.resistivity *= 10;
  harder.conductivity /= 10;
  d.materials.push_back(harder);
  for (std::size_t i = 0; i < d.count(); ++i) d.material[i] = d.x[i] > 0 ? 1 : 0;
  return d;
}

}  // namespace ohm::test

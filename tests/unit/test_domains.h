#pragma once
// Domains that several test files build: the paper's validation cylinder
// (r = 1 mm, l = 5 mm, resistivity of AISI 304L) packed by ohm.pack, and a
// simple-cubic block whose networks are known by hand.
#include <memory>

#include "geometry/box.h"
#include "geometry/cylinder.h"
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

}  // namespace ohm::test

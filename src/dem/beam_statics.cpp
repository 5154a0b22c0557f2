#include "dem/beam_statics.h"

#include <Eigen/SparseCholesky>
#include <cmath>
#include <string>

#include "core/error.h"

namespace ohm {

Eigen::SparseMatrix<double> beam_network_stiffness(const Domain& d, const BeamModel& beams) {
  beams.validate();
  require_bond_lengths(d, "beam bonds");
  const BondGraph& g = d.bonds;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(144 * g.bond_count());
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    const index_t i = g.first[b], j = g.second[b];
    const BeamStiffness k = beam_stiffness(beams, d.radius[i], d.radius[j], g.length[b]);
    const BeamMatrix m = beam_element_matrix(k, (d.position(j) - d.position(i)) / g.length[b]);
    for (int r = 0; r < 12; ++r)
      for (int c = 0; c < 12; ++c) {
        const Eigen::Index row = dof_index(r < 6 ? i : j, r % 6), col = dof_index(c < 6 ? i : j, c % 6);
        entries.emplace_back(row, col, m(r, c));
      }
  }
  const Eigen::Index n = 6 * static_cast<Eigen::Index>(d.count());
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(entries.begin(), entries.end());
  return k;
}

StaticSolution solve_statics(const Eigen::SparseMatrix<double>& k, const std::vector<Support>& supports,
                             const Eigen::VectorXd& loads) {
  const Eigen::Index n = k.rows();
  Eigen::VectorXd held = Eigen::VectorXd::Zero(n);
  std::vector<Eigen::Index> free_index(static_cast<std::size_t>(n), 0);  // position among the free dofs, or -1
  for (const Support& s : supports) {
    const Eigen::Index dof = dof_index(s.element, s.dof);
    if (s.dof < 0 || s.dof > 5 || dof < 0 || dof >= n)
      throw InputError("statics: support on dof " + std::to_string(s.dof) + " of element " +
                       std::to_string(s.element) + " is not in the domain");
    if (free_index[dof] < 0)
      throw InputError("statics: dof " + std::to_string(s.dof) + " of element " + std::to_string(s.element) +
                       " is supported twice");
    free_index[dof] = -1;
    held[dof] = s.value;
  }
  Eigen::Index free = 0;
  for (auto& f : free_index)
    if (f >= 0) f = free++;

  // K_ff u_f = f_f - K_fs u_s.
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free);
  for (Eigen::Index c = 0; c < n; ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(k, c); it; ++it) {
      const Eigen::Index r = it.row();
      if (free_index[r] < 0) continue;
      if (free_index[c] >= 0)
        entries.emplace_back(free_index[r], free_index[c], it.value());
      else
        rhs[free_index[r]] -= it.value() * held[c];
    }
  for (Eigen::Index r = 0; r < n; ++r)
    if (free_index[r] >= 0) rhs[free_index[r]] += loads[r];
  Eigen::SparseMatrix<double> kff(free, free);
  kff.setFromTriplets(entries.begin(), entries.end());

  // Rotations and displacements differ in stiffness by ~ (r_mu / L)^2: scale
  // K_ff to a unit diagonal, so that a small pivot means a free motion.
  const char* singular =
      "statics: the supports leave the domain free to move as a rigid body (or a part of it unbonded): "
      "the stiffness is singular";
  Eigen::VectorXd scale = kff.diagonal();
  for (Eigen::Index r = 0; r < free; ++r) {
    if (!(scale[r] > 0.0)) throw InputError(singular);
    scale[r] = 1.0 / std::sqrt(scale[r]);
  }
  const Eigen::SparseMatrix<double> scaled = scale.asDiagonal() * kff * scale.asDiagonal();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(scaled);
  if (ldlt.info() != Eigen::Success || ldlt.vectorD().minCoeff() <= 1e-10) throw InputError(singular);
  const Eigen::VectorXd uf = scale.asDiagonal() * ldlt.solve(scale.asDiagonal() * rhs);
  if (!uf.allFinite()) throw InputError("statics: the displacements are not finite (stiffness or loads overflow)");

  StaticSolution s;
  s.displacement = held;
  for (Eigen::Index r = 0; r < n; ++r)
    if (free_index[r] >= 0) s.displacement[r] = uf[free_index[r]];
  s.reaction = k * s.displacement - loads;
  for (Eigen::Index r = 0; r < n; ++r)
    if (free_index[r] >= 0) s.reaction[r] = 0.0;
  return s;
}

}  // namespace ohm

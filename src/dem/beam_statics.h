#pragma once
// Linear statics of a beam-bonded domain about its rest state: K u = f with
// 6 dofs per element (displacement, then rotation vector), K the sum of the
// beams' element matrices (beam_bond.h). This is the quasi-static limit of
// the bonded DEM loop (dem/bonded_mechanics.h) at small strain, reached in
// one sparse factorisation instead of thousands of damped steps: the
// calibration of E_mu and the radius ratio runs on it (dem/beam_calibration.h).
#include <Eigen/Sparse>
#include <vector>

#include "core/domain.h"
#include "dem/beam_bond.h"

namespace ohm {

// Dof d of element i is 6 i + d: 0..2 displacement (m), 3..5 rotation (rad).
inline Eigen::Index dof_index(index_t element, int dof) { return 6 * static_cast<Eigen::Index>(element) + dof; }

Eigen::SparseMatrix<double> beam_network_stiffness(const Domain& d, const BeamModel& beams);

// A dof held at a value (displacement in m, rotation in rad).
struct Support {
  index_t element;
  int dof;
  double value;
};

struct StaticSolution {
  Eigen::VectorXd displacement;  // every dof
  Eigen::VectorXd reaction;      // K u - f: the load each support applies (0 at free dofs)
};

// Solves K u = f at the free dofs with the supported dofs held. Throws
// InputError if the supports leave a rigid motion free (the reduced K is
// singular) or a support names a dof twice.
StaticSolution solve_statics(const Eigen::SparseMatrix<double>& stiffness, const std::vector<Support>& supports,
                             const Eigen::VectorXd& loads);

}  // namespace ohm

#pragma once
// What an iterative solver needs of a matrix (cf. MFEM's Operator): its size
// and y = A x. The conjugate gradient knows nothing of spheres.
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace ohm {

// A conjugate gradient's own passes over its direction p, for an operator
// that can fold them into its product (LinearOperator::fuses_direction):
// before the product reads p_i,
//   x_i += alpha p_i,  p_i = d_i r_i + beta p_i
// (the last iteration's step and the next direction, d the diagonal
// preconditioner), when `pending`; while it writes q = A p, the partial
// sums of p_i q_i over the reduction blocks [c sum_block, (c+1) sum_block),
// each summed in row order from 0, as BlockSums sums them.
struct DirectionPasses {
  bool pending = false;  // false: p is already the direction (the first iteration)
  double alpha = 0.0, beta = 0.0;
  double* x = nullptr;
  const double* r = nullptr;
  const double* d = nullptr;
  std::size_t sum_block = 1;
  double* partials = nullptr;  // one per reduction block
};

class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  virtual std::size_t size() const = 0;
  virtual void apply(const std::vector<double>& x, std::vector<double>& y) const = 0;
  // Whether apply_with_direction works with reduction blocks of sum_block
  // rows. Fusing saves a CG iteration two of its passes over the vectors
  // and gives the same bits as making them apart.
  virtual bool fuses_direction(std::size_t /*sum_block*/) const { return false; }
  // q = A p, with `passes` folded in (p updated in place).
  virtual void apply_with_direction(const DirectionPasses& /*passes*/, std::vector<double>& /*p*/,
                                    std::vector<double>& /*q*/) const {
    throw std::logic_error("apply_with_direction: this operator does not fuse the direction passes");
  }
};

}  // namespace ohm

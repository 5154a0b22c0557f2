#pragma once
// What an iterative solver needs of a matrix (cf. MFEM's Operator): its size
// and y = A x. The conjugate gradient knows nothing of spheres.
#include <vector>

namespace ohm {

class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  virtual std::size_t size() const = 0;
  virtual void apply(const std::vector<double>& x, std::vector<double>& y) const = 0;
};

}  // namespace ohm

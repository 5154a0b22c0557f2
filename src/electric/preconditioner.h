#pragma once
// What the conjugate gradient asks of a preconditioner M ~ A^-1: z = M r,
// with M symmetric positive definite (so that PCG stays a CG). One small
// interface, two models: Jacobi here, algebraic multigrid in
// amg_preconditioner.h.
#include <string>
#include <vector>

namespace ohm {

class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  virtual void apply(const std::vector<double>& r, std::vector<double>& z) const = 0;
  // A diagonal M (Jacobi) returns it here, so that the CG folds z = M r
  // into its vector updates instead of making a pass of its own.
  virtual const std::vector<double>* diagonal() const { return nullptr; }
};

// M = D^-1: inverse_diagonal[i] = 1 / A_ii, or 0 for rows outside the system.
class JacobiPreconditioner final : public Preconditioner {
 public:
  explicit JacobiPreconditioner(std::vector<double> inverse_diagonal) : inverse_diagonal_(std::move(inverse_diagonal)) {}
  void apply(const std::vector<double>& r, std::vector<double>& z) const override;
  const std::vector<double>* diagonal() const override { return &inverse_diagonal_; }

 private:
  std::vector<double> inverse_diagonal_;
};

}  // namespace ohm

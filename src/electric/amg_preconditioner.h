#pragma once
// One V-cycle of algebraic multigrid as the CG's preconditioner: hypre's
// BoomerAMG (Henson & Yang, Appl. Numer. Math. 41, 2002), from Debian's
// libhypre. Jacobi-preconditioned CG needs O(h^-1) iterations (134 at 5000
// elements, 590 at 10^6); with multigrid the count stays near 15 whatever
// the element count, at the price of assembling K and a setup that costs a
// few CG solves' worth at small sizes.
//
// Settings (hypre's recommended ones for 3D diffusion, kept fixed): HMIS
// coarsening, extended+i interpolation truncated to 4 entries per row, one
// level of aggressive coarsening, strength threshold 0.25, hybrid symmetric
// Gauss-Seidel smoothing (one sweep down, one up: a symmetric V-cycle, as
// PCG requires). Debian's hypre is built without OpenMP, so the V-cycle
// runs on one thread per rank and is the same for any thread count. On
// several ranks hypre coarsens and smooths across them (each rank sets up
// its own rows): the answer agrees with one rank's to the tolerance, not
// bit for bit (the hierarchy and the Gauss-Seidel sweeps follow the ranks).
#include <memory>
#include <vector>

#include "electric/network_laplacian.h"
#include "electric/preconditioner.h"

namespace ohm {

class AmgPreconditioner final : public Preconditioner {
 public:
  // Assembles this rank's rows of K and sets the hierarchy up (collective
  // over K's ranks). Vectors are K's: this rank's slice.
  explicit AmgPreconditioner(const NetworkLaplacian& K);
  ~AmgPreconditioner() override;
  AmgPreconditioner(const AmgPreconditioner&) = delete;
  AmgPreconditioner& operator=(const AmgPreconditioner&) = delete;

  void apply(const std::vector<double>& r, std::vector<double>& z) const override;
  double setup_seconds() const { return setup_seconds_; }

 private:
  struct Hypre;  // hypre's handles, kept out of this header
  std::unique_ptr<Hypre> h_;
  std::vector<std::int64_t> compact_;  // hypre row (from this rank's first) of each local row, -1 if not free
  double setup_seconds_ = 0.0;
};

}  // namespace ohm

#pragma once
// Heat conduction on the thermal network (DESIGN 1.5):
//   C_i dT_i/dt = sum_j g_ij (T_j - T_i) + Q_i
// with Q_i the heat sources (Joule power, imposed fluxes), elements of a
// fixed-temperature set held, and adiabatic boundaries everywhere else.
//
//   explicit   forward Euler, T += dt/C (sum g (T_j - T_i) + Q). Its step
//              limit is dt_max = min_i C_i / sum_j g_ij over the free
//              elements: at or below it each new temperature is a weighted
//              mean of old ones plus its source, so no temperature can
//              overshoot (the von Neumann limit 2 / lambda_max of C^-1 L is
//              at most twice as long, and oscillates before it diverges).
//   implicit   backward Euler, (C/dt + L) T_new = C/dt T + Q, any dt, solved
//              with the matrix-free CG of the electrical network.
//   steady     L T = Q; every connected component needs a fixed temperature.
// Both time steps conserve sum_i C_i T_i + (heat in) exactly in exact
// arithmetic: the conduction terms cancel pairwise.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/domain.h"
#include "electric/network_laplacian.h"
#include "electric/solvers.h"
#include "parallel/halo.h"
#include "parallel/subdomain.h"
#include "thermal/thermal_network.h"

namespace ohm {

struct TemperatureCondition {
  std::string name;
  std::vector<index_t> elements;
  double value = 0.0;  // K
};

struct HeatFluxCondition {
  std::string name;
  std::vector<index_t> elements;
  double value = 0.0;  // W into the set, shared equally by its elements
};

struct ThermalConditions {
  std::vector<TemperatureCondition> fixed;
  std::vector<HeatFluxCondition> fluxes;
};

enum class Stepping { explicit_euler, implicit_euler };
Stepping parse_stepping(const std::string& name);  // "explicit" | "implicit"
const char* stepping_name(Stepping s);

class HeatConduction {
 public:
  // Throws InputError for empty or out-of-range sets, a non-finite or
  // non-positive temperature, two temperatures on one element.
  HeatConduction(const Domain& d, ThermalNetwork network, const ThermalConditions& bc);
  // On this rank's share of the domain (parallel/subdomain.h): the network
  // built on the share, the conditions of the whole domain (global indices;
  // the share keeps what it holds). Temperatures and sources are then per
  // element of the share; each rank steps its own elements and exchanges
  // the ghosts' new temperatures (explicit), or solves across the ranks
  // (implicit and steady). With "cg" every figure is the one-rank one, bit
  // for bit (ssor-cg's blocks and amg-cg's hierarchy follow the ranks).
  // share and ranks must outlive this object.
  HeatConduction(const Subdomain& share, ThermalNetwork network, const ThermalConditions& bc,
                 const Communicator& ranks);
  ~HeatConduction();
  // Not copied or moved: the cached implicit operator refers to network().
  HeatConduction(const HeatConduction&) = delete;
  HeatConduction& operator=(const HeatConduction&) = delete;

  const ThermalNetwork& network() const { return net_; }
  const std::vector<char>& free() const { return free_; }
  // Imposed temperatures on the fixed elements (others untouched).
  void impose(std::vector<double>& T) const;
  // The heat sources: `power` (W per element, may be empty) plus the fluxes.
  std::vector<double> sources(const std::vector<double>& power) const;

  double explicit_step_limit() const;  // s; infinite if nothing conducts
  // On several ranks each updates the elements it owns (the same bits as
  // one rank); on a share, `ranks` and `gather` are those of the share: it
  // exchanges its ghosts. With gather (the default) the new temperatures are then
  // gathered to all, O(N) per step; without, only the ghosts its bonds
  // reach are exchanged (parallel/halo.h, O(slab surface)), so that T is
  // right on this rank's elements and their neighbours, enough for the
  // next explicit step, and the caller gathers (gather_temperatures) when
  // it needs the whole field: outputs, checkpoints, resistivities.
  void step_explicit(std::vector<double>& T, const std::vector<double>& Q, double dt,
                     const Communicator& ranks = Communicator::self(), bool gather = true) const;
  void gather_temperatures(std::vector<double>& T, const Communicator& ranks) const;
  // Values a rank sends per halo exchange (0 until the first, or on one rank).
  std::size_t halo_values_sent() const;
  SolveReport step_implicit(std::vector<double>& T, const std::vector<double>& Q, double dt,
                            const SolverSettings& solver) const;
  // Throws InputError if a component with a heat source has no fixed temperature.
  SolveReport steady(std::vector<double>& T, const std::vector<double>& Q, const SolverSettings& solver) const;

  // sum_i C_i T_i, J (relative to 0 K): the stored heat.
  double stored_heat(const std::vector<double>& T) const;
  // sum_i v_i over the domain of a field per element held here (the whole
  // domain's, or the share's: its own elements; collective on a share), in
  // reduction blocks: the same bits on any thread and rank count.
  double total(const std::vector<double>& v) const;

 private:
  // sum over this rank's elements of term(i), i local, as total() says.
  template <class Term>
  double owned_sum(Term&& term) const;

  const Domain& d_;
  ThermalNetwork net_;
  const Subdomain* share_ = nullptr;
  const Communicator* share_ranks_ = nullptr;
  ThermalConditions translated_;  // a share's conditions in its numbering
  const ThermalConditions& bc_;
  std::vector<double> flux_size_;  // elements of each whole flux set
  std::size_t first_ = 0, last_ = 0;  // the elements this rank steps (a share's own)
  std::vector<char> free_;
  std::vector<double> imposed_;
  // Kept between steps: the explicit step's new temperatures, and the
  // implicit operator C/dt + K with the dt it was built for (a run keeps dt,
  // so it is laid out once, not at every step), with its solver's set-up
  // (the SSOR split, the multigrid hierarchy) for the solver named.
  mutable std::vector<double> next_;
  mutable std::unique_ptr<NetworkLaplacian> implicit_;
  mutable std::unique_ptr<NetworkSolver> implicit_solver_;  // on *implicit_
  // The ghosts of this rank's elements, made on the first halo-only step.
  mutable std::unique_ptr<Halo> halo_;
  mutable std::vector<double> local_;  // owned then ghost values, for the exchange
  mutable double implicit_dt_ = 0.0;

  // ssor-cg sweeps in slabs from the hottest imposed temperature to the
  // coldest, as the electric solve does across its field
  // (electric/sweep_order.h), unless the settings name levels; and
  // deflated-ssor-cg deflates on cubes of the domain (electric/deflation.h)
  // unless they name cells: solver with those levels and cells, made once
  // (both collective on a share), the cells again for other
  // aggregate_rows.
  SolverSettings swept(const SolverSettings& solver) const;
  mutable std::vector<std::int32_t> sweep_levels_, coarse_cells_;
  mutable bool sweep_levels_made_ = false;  // (a share may hold no element)
  mutable std::optional<std::size_t> coarse_cells_rows_;  // the aggregate_rows coarse_cells_ were made for

  void impose_conditions();  // free_ and imposed_ from bc_, checked
  std::unique_ptr<NetworkLaplacian> operator_on(const std::vector<char>& free, const std::vector<double>& shift,
                                                const Communicator& ranks) const;
};

}  // namespace ohm

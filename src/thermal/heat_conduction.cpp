#include "thermal/heat_conduction.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/block_sums.h"
#include "core/error.h"
#include "core/parallel_for.h"
#include "electric/components.h"
#include "electric/deflation.h"
#include "electric/network_laplacian.h"
#include "electric/sweep_order.h"

namespace ohm {

Stepping parse_stepping(const std::string& name) {
  if (name == "explicit") return Stepping::explicit_euler;
  if (name == "implicit") return Stepping::implicit_euler;
  throw InputError("stepping must be \"explicit\" or \"implicit\", got \"" + name + "\"");
}

const char* stepping_name(Stepping s) { return s == Stepping::explicit_euler ? "explicit" : "implicit"; }

namespace {
void check_set(const std::vector<index_t>& elements, std::size_t n, const std::string& what) {
  if (elements.empty()) throw InputError(what + ": the element set is empty");
  for (index_t i : elements)
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw InputError(what + ": element " + std::to_string(i) + " does not exist (the domain has " + std::to_string(n) +
                       ")");
}

// The conditions in a share's numbering: each set keeps the elements the
// share holds. Checked against the whole domain first.
ThermalConditions translate(const Subdomain& share, const ThermalConditions& bc) {
  const std::size_t whole = share.partition.start.back();
  ThermalConditions local;
  for (const TemperatureCondition& t : bc.fixed) {
    check_set(t.elements, whole, "temperature '" + t.name + "'");
    local.fixed.push_back({t.name, share.held(t.elements), t.value});
  }
  for (const HeatFluxCondition& q : bc.fluxes) {
    check_set(q.elements, whole, "heat flux '" + q.name + "'");
    local.fluxes.push_back({q.name, share.held(q.elements), q.value});
  }
  return local;
}
}  // namespace

HeatConduction::HeatConduction(const Subdomain& share, ThermalNetwork network, const ThermalConditions& bc,
                               const Communicator& ranks)
    : d_(share.domain), net_(std::move(network)), share_(&share), share_ranks_(&ranks),
      translated_(translate(share, bc)), bc_(translated_), free_(share.element.size(), 1),
      imposed_(share.element.size(), 0.0) {
  for (const HeatFluxCondition& q : bc.fluxes) flux_size_.push_back(static_cast<double>(q.elements.size()));
  first_ = share.owned_begin;
  last_ = share.owned_end;
  impose_conditions();
}

HeatConduction::HeatConduction(const Domain& d, ThermalNetwork network, const ThermalConditions& bc)
    : d_(d), net_(std::move(network)), bc_(bc), free_(d.count(), 1), imposed_(d.count(), 0.0) {
  for (const HeatFluxCondition& q : bc.fluxes) flux_size_.push_back(static_cast<double>(q.elements.size()));
  last_ = d.count();
  impose_conditions();
}

void HeatConduction::impose_conditions() {
  const std::size_t n = d_.count();
  const ThermalConditions& bc = bc_;
  for (const TemperatureCondition& t : bc.fixed) {
    const std::string what = "temperature '" + t.name + "'";
    if (!share_) check_set(t.elements, n, what);
    if (!std::isfinite(t.value) || t.value <= 0)
      throw InputError(what + ": must be a positive absolute temperature in K, got " + std::to_string(t.value));
    for (index_t i : t.elements) {
      if (!free_[i] && imposed_[i] != t.value)
        throw InputError("element " + std::to_string(share_ ? share_->element[i] : i) + " has two imposed temperatures (" +
                         std::to_string(imposed_[i]) + " and " + std::to_string(t.value) + " K, set '" + t.name + "')");
      free_[i] = 0;
      imposed_[i] = t.value;
    }
  }
  for (const HeatFluxCondition& q : bc.fluxes) {
    if (!share_) check_set(q.elements, n, "heat flux '" + q.name + "'");
    if (!std::isfinite(q.value)) throw InputError("heat flux '" + q.name + "': value must be finite");
  }
}

HeatConduction::~HeatConduction() = default;

void HeatConduction::impose(std::vector<double>& T) const {
  for (std::size_t i = 0; i < T.size(); ++i)
    if (!free_[i]) T[i] = imposed_[i];
}

std::vector<double> HeatConduction::sources(const std::vector<double>& power) const {
  std::vector<double> Q = power.empty() ? std::vector<double>(d_.count(), 0.0) : power;
  for (std::size_t k = 0; k < bc_.fluxes.size(); ++k)
    for (index_t i : bc_.fluxes[k].elements) Q[i] += bc_.fluxes[k].value / flux_size_[k];
  return Q;
}

double HeatConduction::explicit_step_limit() const {
  const BondGraph& g = d_.bonds;
  double limit = std::numeric_limits<double>::infinity();
  for (std::size_t i = first_; i < last_; ++i) {
    if (!free_[i]) continue;
    double sum = 0.0;
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) sum += net_.conductance[g.bond[k]];
    if (sum > 0) limit = std::min(limit, net_.capacity[i] / sum);
  }
  return share_ ? -share_ranks_->largest(-limit) : limit;
}

void HeatConduction::step_explicit(std::vector<double>& T, const std::vector<double>& Q, double dt,
                                   const Communicator& ranks, bool gather) const {
  const BondGraph& g = d_.bonds;
  const std::size_t n = d_.count();
  std::vector<double>& next = next_;
  next.resize(n);
  // Each rank updates the elements it owns, then all hold all of them (the
  // range is computed, not a partition built: this runs every step); on a
  // share, its own elements, then its ghosts from their owners.
  const std::size_t first = share_ ? first_ : partition_start(n, ranks.size(), ranks.rank());
  const std::size_t last = share_ ? last_ : partition_start(n, ranks.size(), ranks.rank() + 1);
  parallel_for(last - first, [&](std::size_t r) {
    const std::size_t i = first + r;  // row r of this rank
    if (!free_[i]) {
      next[i] = imposed_[i];
      return;
    }
    double flow = Q[i];
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k)
      flow += net_.conductance[g.bond[k]] * (T[g.neighbor[k]] - T[i]);
    next[i] = T[i] + dt * flow / net_.capacity[i];
  });
  if (share_ && share_ranks_->distributed()) {
    std::copy(next.begin() + static_cast<std::ptrdiff_t>(first), next.begin() + static_cast<std::ptrdiff_t>(last),
              T.begin() + static_cast<std::ptrdiff_t>(first));
    if (!halo_) halo_ = std::make_unique<Halo>(*share_, *share_ranks_);
    halo_->begin_exchange(T);
    halo_->finish_exchange(T);
    return;
  }
  if (share_ || !ranks.distributed()) {
    T.swap(next);
    return;
  }
  if (gather) {
    ranks.allgather(next.data() + first, ranks.partition(n), next.data());
    T.swap(next);
    return;
  }
  // Halo only: this rank's new values into T, the ghosts' from their owners.
  if (!halo_) halo_ = std::make_unique<Halo>(g, ranks.partition(n), ranks);
  const std::size_t owned = last - first;
  local_.resize(owned + halo_->ghosts());
  std::copy(next.begin() + static_cast<std::ptrdiff_t>(first), next.begin() + static_cast<std::ptrdiff_t>(last),
            local_.begin());
  halo_->begin_exchange(local_);
  std::copy(local_.begin(), local_.begin() + static_cast<std::ptrdiff_t>(owned),
            T.begin() + static_cast<std::ptrdiff_t>(first));
  halo_->finish_exchange(local_);
  for (std::size_t k = 0; k < halo_->ghosts(); ++k) T[halo_->ghost(k)] = local_[owned + k];
}

void HeatConduction::gather_temperatures(std::vector<double>& T, const Communicator& ranks) const {
  if (share_ || !ranks.distributed()) return;  // a share holds no more than its own and its ghosts
  const std::size_t n = d_.count();
  const std::size_t first = partition_start(n, ranks.size(), ranks.rank());
  ranks.allgather(T.data() + first, ranks.partition(n), T.data());  // in place
}

std::size_t HeatConduction::halo_values_sent() const { return halo_ ? halo_->values_sent() : 0; }

namespace {
// A x = rhs_free + (fixed neighbours' share) on the free elements, A being
// K or C/dt + K restricted to them; x starts from T.
SolveReport solve_free(const Domain& d, const ThermalNetwork& net, const std::vector<char>& free,
                       const std::vector<double>& imposed, NetworkSolver& A, const std::vector<double>& rhs_free,
                       std::vector<double>& T, const SolverSettings& solver) {
  const BondGraph& g = d.bonds;
  const std::size_t n = d.count();
  std::vector<double> rhs(n, 0.0);
  parallel_for(n, [&](std::size_t i) {
    if (!free[i]) return;
    double s = rhs_free[i];
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k)
      if (!free[g.neighbor[k]]) s += net.conductance[g.bond[k]] * imposed[g.neighbor[k]];
    rhs[i] = s;
  });
  std::vector<double> x(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    if (free[i]) x[i] = T[i];  // warm start from the current temperatures
  const SolveReport report = A.solve(rhs, x, solver);
  if (!report.converged)
    throw InputError("thermal: solver '" + report.solver + "' failed: " + report.failure);
  for (std::size_t i = 0; i < n; ++i) T[i] = free[i] ? x[i] : imposed[i];
  return report;
}
}  // namespace

SolveReport HeatConduction::step_implicit(std::vector<double>& T, const std::vector<double>& Q, double dt,
                                          const SolverSettings& solver) const {
  const std::size_t n = d_.count();
  const Communicator& ranks = share_ ? *share_ranks_ : solver.ranks();
  if (!implicit_ || implicit_dt_ != dt || &implicit_->communicator() != &ranks) {
    implicit_solver_.reset();  // it refers to the operator replaced here
    std::vector<double> shift(n);
    for (std::size_t i = 0; i < n; ++i) shift[i] = net_.capacity[i] / dt;
    implicit_ = operator_on(free_, shift, ranks);
    implicit_dt_ = dt;
  }
  if (!implicit_solver_ || implicit_solver_->name() != solver.name)
    implicit_solver_ = std::make_unique<NetworkSolver>(*implicit_, solver.name);
  std::vector<double> rhs(n);
  for (std::size_t i = 0; i < n; ++i) rhs[i] = net_.capacity[i] / dt * T[i] + Q[i];
  return solve_free(d_, net_, free_, imposed_, *implicit_solver_, rhs, T, swept(solver));
}

SolveReport HeatConduction::steady(std::vector<double>& T, const std::vector<double>& Q, const SolverSettings& solver) const {
  // A component with no fixed temperature has no steady state if heat
  // enters it; if none does (a rattler, an unheated island) it keeps its
  // temperature.
  const std::size_t n = d_.count();
  // Components by label: their number on the whole domain, their smallest
  // global index on a share (electric/components.h).
  std::vector<std::int64_t> label(n);
  if (share_) {
    if (!halo_) halo_ = std::make_unique<Halo>(*share_, *share_ranks_);
    label = share_components(*share_, halo_.get(), *share_ranks_, &net_.conductance).label;
  } else {
    const Components comp = connected_components(d_.bonds, n, &net_.conductance);
    for (std::size_t i = 0; i < n; ++i) label[i] = comp.id[i];
  }
  const Communicator& ranks = share_ ? *share_ranks_ : Communicator::self();  // whole: every rank holds all
  std::vector<std::int64_t> anchors, heated_labels;
  for (std::size_t i = 0; i < n; ++i)
    if (!free_[i]) anchors.push_back(label[i]);
  for (std::size_t i = first_; i < last_; ++i)
    if (std::abs(Q[i]) > 0) heated_labels.push_back(label[i]);
  anchors = ranks.union_of(std::move(anchors));
  heated_labels = ranks.union_of(std::move(heated_labels));
  auto in = [&](const std::vector<std::int64_t>& labels, std::size_t i) {
    return std::binary_search(labels.begin(), labels.end(), label[i]);
  };
  std::vector<char> free = free_;
  std::vector<double> imposed = imposed_;
  std::uint64_t heated = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (in(anchors, i)) continue;
    if (in(heated_labels, i) && i >= first_ && i < last_) ++heated;
    free[i] = 0;
    imposed[i] = T[i];
  }
  heated = ranks.total(heated);
  if (heated > 0)
    throw InputError("thermal steady state: " + std::to_string(heated) +
                     " heated element(s) lie in components with no fixed temperature, where an adiabatic steady "
                     "state does not exist (fix a temperature with sim:temperature{...}, or run in time)");
  const std::unique_ptr<NetworkLaplacian> K = operator_on(free, {}, share_ ? *share_ranks_ : solver.ranks());
  NetworkSolver once(*K, solver.name);
  return solve_free(d_, net_, free, imposed, once, Q, T, swept(solver));
}

SolverSettings HeatConduction::swept(const SolverSettings& solver) const {
  SolverSettings s = solver;
  if (uses_coarse_cells(s.name) && !s.coarse_cells) {
    // (on a share the grid of the whole domain, made by all its ranks together)
    if (coarse_cells_rows_ != s.aggregate_rows)
      coarse_cells_ = share_ ? coarse_cells(*share_, s.aggregate_rows, *share_ranks_) : coarse_cells(d_, s.aggregate_rows);
    coarse_cells_rows_ = s.aggregate_rows;
    s.coarse_cells = &coarse_cells_;
  }
  if (!uses_sweep_levels(s.name) || s.sweep_levels) return s;
  if (!sweep_levels_made_) {
    // On a share the slabs are placed from bounds over its ranks; the whole
    // domain is every rank's, so its own bounds are everyone's.
    sweep_levels_ = field_sweep_levels(d_, bc_.fixed, share_ ? *share_ranks_ : Communicator::self());
    sweep_levels_made_ = true;
  }
  s.sweep_levels = &sweep_levels_;
  return s;
}

std::unique_ptr<NetworkLaplacian> HeatConduction::operator_on(const std::vector<char>& free,
                                                              const std::vector<double>& shift,
                                                              const Communicator& ranks) const {
  if (share_) return std::make_unique<NetworkLaplacian>(*share_, net_.conductance, free, shift, ranks);
  return std::make_unique<NetworkLaplacian>(d_.bonds, net_.conductance, free, shift, ranks);
}

template <class Term>
double HeatConduction::owned_sum(Term&& term) const {
  if (!share_) {
    BlockSums sums(d_.count());
    return sums.sum(term);
  }
  // The share's own elements in the whole range's blocks (ranks own whole
  // blocks), every block's partial gathered and added in order.
  const Partition& p = share_->partition;
  BlockSums sums(last_ - first_, p.block);
  const std::size_t first = first_;
  sums.sum([&](std::size_t r) { return term(first + r); });
  double sum = 0.0;
  share_ranks_->ordered_sums(sums.a.data(), p, 1, &sum);
  return sum;
}

double HeatConduction::stored_heat(const std::vector<double>& T) const {
  const double* c = net_.capacity.data();
  const double* t = T.data();
  return owned_sum([=](std::size_t i) { return c[i] * t[i]; });
}

double HeatConduction::total(const std::vector<double>& v) const {
  if (v.size() != d_.count())
    throw InputError("heat conduction: a field of " + std::to_string(v.size()) + " values for " +
                     std::to_string(d_.count()) + " elements");
  const double* x = v.data();
  return owned_sum([=](std::size_t i) { return x[i]; });
}

}  // namespace ohm

#include "electric/electric_solve.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>

#include "core/error.h"
#include "core/parallel_for.h"
#include "electric/components.h"
#include "electric/deflation.h"
#include "electric/sweep_order.h"
#include "parallel/halo.h"

namespace ohm {

FloatingPolicy parse_floating_policy(const std::string& name) {
  if (name == "drop") return FloatingPolicy::drop;
  if (name == "error") return FloatingPolicy::error;
  throw InputError("floating must be \"drop\" or \"error\", got \"" + name + "\"");
}

namespace {
enum Role : char { free_element = 1, fixed_element = 2, floating_element = 0 };

// Where the solve's elements live (DESIGN 3): the whole domain, or this
// rank's share of it (parallel/subdomain.h), whose conditions were
// translated to its numbering. Each rank evaluates its own elements; a sum
// over a condition's elements is taken in the order of the whole set,
// whatever the ranks, so it is the same bits as on one rank.
struct Layout {
  std::size_t begin = 0, end = 0;  // the elements this rank evaluates
  const Subdomain* share = nullptr;
  // The share's ranks; for the whole domain one rank, whatever the solver
  // runs on (every rank holds every value).
  const Communicator* ranks = &Communicator::self();
  // On a share, per potential and current condition: the position in the
  // whole set of each of its elements held here; and each current set's size.
  std::vector<std::vector<std::int64_t>> potential_at, current_at;
  std::vector<double> current_size;
  // Per potential condition: a face electrode (whose elements may all be on
  // other ranks, leaving its contact sections empty here).
  std::vector<char> face;

  bool held(std::size_t k) const { return !face[k]; }
  bool own(index_t i) const { return static_cast<std::size_t>(i) >= begin && static_cast<std::size_t>(i) < end; }
  index_t global(index_t i) const { return share ? share->element[i] : i; }
  // sum over k of value(k), k over the elements of a condition (at: their
  // positions in the whole set, null for the whole domain), in set order.
  template <class Value>
  double ordered_sum(const std::vector<index_t>& elements, const std::vector<std::int64_t>* at, Value value) const {
    double total = 0.0;
    if (!share) {
      for (std::size_t k = 0; k < elements.size(); ++k) total += value(k);
      return total;
    }
    std::vector<std::int64_t> position;
    std::vector<double> part;
    for (std::size_t k = 0; k < elements.size(); ++k)
      if (own(elements[k])) {
        position.push_back((*at)[k]);
        part.push_back(value(k));
      }
    position = ranks->concatenate(position);
    part = ranks->concatenate(part);
    std::vector<std::size_t> order(position.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return position[a] < position[b]; });
    for (std::size_t k : order) total += part[k];
    return total;
  }
};

void check_elements(const std::vector<index_t>& elements, std::size_t n, const std::string& what) {
  if (elements.empty()) throw InputError(what + ": the element set is empty");
  for (index_t i : elements)
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw InputError(what + ": element " + std::to_string(i) + " does not exist (the domain has " +
                       std::to_string(n) + ")");
}

void check_bond(index_t b, std::size_t bonds) {
  if (b < 0 || static_cast<std::size_t>(b) >= bonds)
    throw InputError("emf: bond " + std::to_string(b) + " does not exist (the domain has " + std::to_string(bonds) +
                     " bonds)");
}

// 1. Which elements carry an imposed potential, which are free, which float.
// A bond of conductance 0 (broken) joins nothing.
std::vector<char> classify(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                           const ElectricSettings& settings, const Layout& at, std::vector<double>& u,
                           ElectricSolution& out) {
  const std::size_t n = d.count();
  std::vector<char> role(n, free_element);
  std::vector<double> imposed(n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t e = 0; e < bc.potentials.size(); ++e) {
    const PotentialCondition& p = bc.potentials[e];
    if (!at.share) check_elements(p.elements, n, "potential '" + p.name + "'");  // a share's: when translated
    if (!std::isfinite(p.value)) throw InputError("potential '" + p.name + "': value must be finite");
    if (!at.held(e)) {  // a face electrode: its elements stay free, joined to it
      if (p.contact.size() != p.elements.size())
        throw InputError("potential '" + p.name + "': " + std::to_string(p.contact.size()) + " contact sections for " +
                         std::to_string(p.elements.size()) + " elements");
      for (double c : p.contact)
        if (!(c > 0) || !std::isfinite(c))
          throw InputError("potential '" + p.name + "': a contact section A / h must be positive and finite");
      continue;
    }
    for (index_t i : p.elements) {
      if (role[i] == fixed_element && imposed[i] != p.value)
        throw InputError("element " + std::to_string(at.global(i)) + " has two imposed potentials (" +
                         std::to_string(imposed[i]) + " and " + std::to_string(p.value) + " V, set '" + p.name + "')");
      role[i] = fixed_element;
      imposed[i] = p.value;
    }
  }
  // Components without an imposed potential float. A component is named by
  // a label: its number on the whole domain, its smallest global index on a share.
  std::vector<std::int64_t> label(n);
  if (at.share) {
    const Halo halo(*at.share, *at.ranks);
    label = share_components(*at.share, &halo, *at.ranks, &net.conductance).label;
  } else {
    const Components comp = connected_components(d.bonds, n, &net.conductance);
    for (std::size_t i = 0; i < n; ++i) label[i] = comp.id[i];
  }
  std::vector<std::int64_t> anchors;
  for (std::size_t i = 0; i < n; ++i)
    if (role[i] == fixed_element) anchors.push_back(label[i]);
  for (std::size_t e = 0; e < bc.potentials.size(); ++e)
    if (!at.held(e))
      for (index_t i : bc.potentials[e].elements) anchors.push_back(label[i]);
  anchors = at.ranks->union_of(std::move(anchors));
  auto anchored = [&](std::size_t i) { return std::binary_search(anchors.begin(), anchors.end(), label[i]); };
  std::vector<std::int64_t> floating_labels, floating_ids;
  for (std::size_t i = at.begin; i < at.end; ++i)
    if (!anchored(i)) {
      floating_labels.push_back(label[i]);
      floating_ids.push_back(at.global(static_cast<index_t>(i)));
    }
  out.floating_elements = at.ranks->total(floating_ids.size());
  out.floating_components = at.ranks->union_of(std::move(floating_labels)).size();
  if (out.floating_components > 0) {
    out.floating_message = std::to_string(out.floating_components) + " connected component(s) with " +
                           std::to_string(out.floating_elements) + " element(s) touch no imposed potential";
    if (settings.floating == FloatingPolicy::error)
      throw InputError("electric: " + out.floating_message + " (floating = \"error\"; use floating = \"drop\" to "
                       "leave them out)");
    for (std::size_t i = 0; i < n; ++i)
      if (!anchored(i)) role[i] = floating_element;
    for (std::int64_t i : at.ranks->union_of(std::move(floating_ids))) out.floating_ids.push_back(static_cast<index_t>(i));
  }
  // Open circuit: two electrodes that no component joins.
  if (bc.potentials.size() == 2) {
    std::vector<std::int64_t> touched[2];
    for (int e = 0; e < 2; ++e) {
      for (index_t i : bc.potentials[e].elements) touched[e].push_back(label[i]);
      touched[e] = at.ranks->union_of(std::move(touched[e]));
    }
    std::vector<std::int64_t> both;
    std::set_intersection(touched[0].begin(), touched[0].end(), touched[1].begin(), touched[1].end(),
                          std::back_inserter(both));
    out.open_circuit = both.empty();
  }
  for (const CurrentCondition& c : bc.currents) {
    if (!at.share) check_elements(c.elements, n, "current '" + c.name + "'");
    for (index_t i : c.elements)
      if (role[i] == floating_element && c.value != 0)
        throw InputError("current '" + c.name + "': element " + std::to_string(at.global(i)) +
                         " is in a component with no imposed potential, so the current has nowhere to go");
  }
  u.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    if (role[i] == fixed_element) u[i] = imposed[i];
  return role;
}

// g_i = (A_i / h_i) / rho_i between element i and face electrode p.
double contact_conductance(const ElectricalNetwork& net, const PotentialCondition& p, std::size_t m) {
  return p.contact[m] / net.resistivity[p.elements[m]];
}

// 2. rhs = A^T C b + I_injected + (fixed neighbours' share of K u)
//    + g_i V at the elements of face electrodes, whose g_i go to `shift`
//    (K's diagonal), on this rank's rows. `emf` per bond, from the
//    conditions (translated to a share's bonds).
std::vector<double> right_hand_side(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                    const Layout& at, const std::vector<char>& role, const std::vector<double>& u,
                                    std::vector<double>& emf, std::vector<double>& shift) {
  const std::size_t n = d.count();
  const BondGraph& g = d.bonds;
  std::vector<double> rhs(n, 0.0);
  emf.assign(g.bond_count(), 0.0);
  const bool with_emf = !bc.emfs.empty();
  for (const EmfCondition& e : bc.emfs)
    for (index_t b : e.bonds) {
      check_bond(b, g.bond_count());
      emf[b] += e.value;
    }
  for (std::size_t k = 0; k < bc.currents.size(); ++k) {
    const CurrentCondition& c = bc.currents[k];
    const double size = at.share ? at.current_size[k] : static_cast<double>(c.elements.size());
    for (index_t i : c.elements) rhs[i] += c.value / size;
  }
  parallel_for(at.end - at.begin, [&](std::size_t r) {
    const std::size_t i = at.begin + r;
    if (role[i] != free_element) {
      rhs[i] = 0.0;
      return;
    }
    double s = rhs[i];
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
      const index_t j = g.neighbor[k], b = g.bond[k];
      const double c = net.conductance[b];
      // (A^T C b)_i: -c b where i is the bond's first element, +c b where
      // second (only with EMFs: every other term is 0, and which end i is
      // is a coin toss that mispredicts at every other bond).
      if (with_emf) s += (g.first[b] == static_cast<index_t>(i) ? -c : c) * emf[b];
      if (role[j] == fixed_element) s += c * u[j];
    }
    rhs[i] = s;
  });
  shift.clear();
  for (std::size_t e = 0; e < bc.potentials.size(); ++e) {
    const PotentialCondition& p = bc.potentials[e];
    if (at.held(e)) continue;
    if (shift.empty()) shift.assign(n, 0.0);
    for (std::size_t m = 0; m < p.elements.size(); ++m) {
      const index_t i = p.elements[m];
      if (role[i] != free_element) continue;
      const double c = contact_conductance(net, p, m);
      shift[i] += c;
      rhs[i] += c * p.value;
    }
  }
  return rhs;
}

// The conditions on the whole domain in the numbering of a share: each set
// keeps the elements the share holds, with their positions in the whole set
// (at), and the EMFs the bonds it holds. Checked against the whole domain
// first, so that every rank refuses the same conditions.
ElectricalConditions translate(const Subdomain& share, const ElectricalConditions& bc, Layout& at) {
  const std::size_t whole = share.partition.start.back();
  ElectricalConditions local;
  for (const PotentialCondition& p : bc.potentials) {
    check_elements(p.elements, whole, "potential '" + p.name + "'");
    if (!p.held() && p.contact.size() != p.elements.size())
      throw InputError("potential '" + p.name + "': " + std::to_string(p.contact.size()) + " contact sections for " +
                       std::to_string(p.elements.size()) + " elements");
    at.face.push_back(!p.held());
    std::vector<std::int64_t>& position = at.potential_at.emplace_back();
    PotentialCondition& q =
        local.potentials.emplace_back(PotentialCondition{p.name, share.held(p.elements, &position), p.value});
    if (!p.held())
      for (std::int64_t k : position) q.contact.push_back(p.contact[k]);
  }
  for (const CurrentCondition& c : bc.currents) {
    check_elements(c.elements, whole, "current '" + c.name + "'");
    at.current_size.push_back(static_cast<double>(c.elements.size()));
    local.currents.push_back({c.name, share.held(c.elements, &at.current_at.emplace_back()), c.value});
  }
  for (const EmfCondition& e : bc.emfs) {
    EmfCondition& q = local.emfs.emplace_back(EmfCondition{{}, e.value});
    for (index_t b : e.bonds) {
      check_bond(b, share.whole_bonds);
      if (const std::int64_t l = share.local_bond(b); l >= 0) q.bonds.push_back(static_cast<index_t>(l));
    }
  }
  return local;
}

ElectricSolution solve(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                       const ElectricSettings& settings, const Layout& at, const std::vector<double>* warm_start) {
  ElectricSolution out;
  const std::size_t n = d.count();
  const BondGraph& g = d.bonds;
  if (bc.potentials.empty()) throw InputError("electric: no imposed potential (sim:potential{...}): K is singular");

  std::vector<double> u;
  const std::vector<char> role = classify(d, net, bc, settings, at, u, out);
  std::vector<double> emf, shift;
  const std::vector<double> rhs = right_hand_side(d, net, bc, at, role, u, emf, shift);

  std::vector<char> free(n);
  for (std::size_t i = 0; i < n; ++i) free[i] = role[i] == free_element;
  const std::unique_ptr<const NetworkLaplacian> operator_K =
      at.share ? std::make_unique<const NetworkLaplacian>(*at.share, net.conductance, free, shift, *at.ranks)
               : std::make_unique<const NetworkLaplacian>(g, net.conductance, free, shift, settings.solver.ranks());
  const NetworkLaplacian& K = *operator_K;
  std::vector<double> x(n, 0.0);
  if (warm_start && warm_start->size() == n)
    for (std::size_t i = 0; i < n; ++i)
      if (free[i] && std::isfinite((*warm_start)[i])) x[i] = (*warm_start)[i];
  // A solver that sweeps rows in order (ssor-cg) sweeps in slabs across
  // the field (sweep_order.h).
  SolverSettings solver_settings = settings.solver;
  std::vector<std::int32_t> levels;
  if (uses_sweep_levels(solver_settings.name) && !solver_settings.sweep_levels) {
    levels = field_sweep_levels(d, bc, *at.ranks);
    solver_settings.sweep_levels = &levels;
  }
  // A solver that deflates does so on cubes of the domain (deflation.h);
  // on a share, the whole domain's grid, made by its ranks together.
  std::vector<std::int32_t> cells;
  if (uses_coarse_cells(solver_settings.name) && !solver_settings.coarse_cells) {
    const std::size_t rows = solver_settings.aggregate_rows;
    cells = at.share ? coarse_cells(*at.share, rows, *at.ranks) : coarse_cells(d, rows);
    solver_settings.coarse_cells = &cells;
  }
  NetworkSolver solver(K, solver_settings.name);  // set up once for the refinement rounds too
  out.report = solver.solve(rhs, x, solver_settings);
  if (!out.report.converged)
    throw InputError("electric: solver '" + out.report.solver + "' failed: " + out.report.failure + " (residual " +
                     number_text(out.report.residual) + ", tolerance " + number_text(settings.solver.tolerance) +
                     ")");

  // 3-4. Potentials, branch currents, electrode currents and Kirchhoff's law
  // at the free elements, from the solver's x.
  auto evaluate = [&] {
    // 3. Potentials and branch currents w = C (b - A u), from first to second.
    out.potential.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      out.potential[i] = role[i] == free_element    ? x[i]
                         : role[i] == fixed_element ? u[i]
                                                    : std::numeric_limits<double>::quiet_NaN();
    out.current.assign(g.bond_count(), 0.0);
    out.voltage_drop.assign(g.bond_count(), 0.0);
    parallel_for(g.bond_count(), [&](std::size_t b) {
      const index_t i = g.first[b], j = g.second[b];
      // (i and j float together, unless a broken bond, conductance 0, joins them)
      if (role[i] == floating_element || role[j] == floating_element) return;
      out.voltage_drop[b] = out.potential[i] - out.potential[j];
      out.current[b] = net.conductance[b] * (out.voltage_drop[b] + emf[b]);
    });

    // 4. Electrode currents (bonds inside the set cancel) and the resistance.
    // leaving_one needs every bond of i: only for this rank's own elements.
    // (The bond's direction picks the sign from a table, not a branch:
    // which end i is is a coin toss. i is the bond's first element where
    // its neighbour is the larger, since first < second.)
    auto leaving_one = [&](index_t i) {
      double total = 0.0;
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const double current = out.current[g.bond[k]], signed_current[2] = {-current, current};
        total += signed_current[g.neighbor[k] > i];
      }
      return total;
    };
    auto potential_at = [&](std::size_t e) { return at.share ? &at.potential_at[e] : nullptr; };
    auto current_at = [&](std::size_t k) { return at.share ? &at.current_at[k] : nullptr; };
    auto current_size = [&](std::size_t k) {
      return at.share ? at.current_size[k] : static_cast<double>(bc.currents[k].elements.size());
    };
    // Kirchhoff's current law at the free elements, as solved: what
    // current conditions and face electrodes inject.
    std::vector<double> injected(n, 0.0);
    for (std::size_t k = 0; k < bc.currents.size(); ++k)
      for (index_t i : bc.currents[k].elements) injected[i] += bc.currents[k].value / current_size(k);
    out.electrode_current.clear();
    out.contact_power.clear();
    for (std::size_t e = 0; e < bc.potentials.size(); ++e) {
      const PotentialCondition& p = bc.potentials[e];
      if (at.held(e)) {
        out.electrode_current.push_back(
            at.ordered_sum(p.elements, potential_at(e), [&](std::size_t k) { return leaving_one(p.elements[k]); }));
        continue;
      }
      // A face electrode: its current enters through the elements' contacts.
      if (out.contact_power.empty()) out.contact_power.assign(n, 0.0);
      for (std::size_t m = 0; m < p.elements.size(); ++m) {
        const index_t i = p.elements[m];
        const double c = contact_conductance(net, p, m), drop = p.value - out.potential[i];
        injected[i] += c * drop;
        out.contact_power[i] += c * drop * drop;
      }
      out.electrode_current.push_back(at.ordered_sum(p.elements, potential_at(e), [&](std::size_t m) {
        return contact_conductance(net, p, m) * (p.value - out.potential[p.elements[m]]);
      }));
    }
    double imbalance = 0.0, scale = 0.0;
    const std::size_t first = at.begin, last = at.end;
  #pragma omp parallel for schedule(static) reduction(max : imbalance)
    for (std::size_t i = first; i < last; ++i)
      if (role[i] == free_element)
        imbalance = std::max(imbalance, std::abs(leaving_one(static_cast<index_t>(i)) - injected[i]));
    imbalance = at.ranks->largest(imbalance);
    for (double I : out.electrode_current) scale = std::max(scale, std::abs(I));
    for (const CurrentCondition& c : bc.currents) scale = std::max(scale, std::abs(c.value));
    out.kirchhoff_residual = scale > 0 ? imbalance / scale : imbalance;
    out.injected_potential.clear();
    for (std::size_t k = 0; k < bc.currents.size(); ++k) {
      const std::vector<index_t>& elements = bc.currents[k].elements;
      const double sum = at.ordered_sum(elements, current_at(k), [&](std::size_t m) { return out.potential[elements[m]]; });
      out.injected_potential.push_back(sum / current_size(k));
    }
  };
  evaluate();

  // 5. Strong contrasts: ||rhs|| counts the currents that only circulate
  // through a low-resistance region next to an electrode (c_1 V with c_1 up
  // to 1e12 times the conductances that carry the net current), so a
  // relative residual of tol can leave the electrode currents unbalanced
  // by tol x contrast. An iterative solve is tightened, warm-started, until
  // Kirchhoff's law holds to 100 x tol relative to the electrode current,
  // or until round-off stops the gain (each round must halve the imbalance).
  const bool iterative = is_iterative(settings.solver.name);
  const double target = 100 * settings.solver.tolerance;
  SolverSettings tighter = solver_settings;
  tighter.max_iterations = 2 * out.report.iterations + 100;
  for (int round = 0; iterative && round < 4 && out.kirchhoff_residual > target; ++round) {
    tighter.tolerance = std::max(1e-18, 0.1 * tighter.tolerance * target / out.kirchhoff_residual);
    const std::vector<double> before = x;
    const double imbalance = out.kirchhoff_residual;
    const SolveReport more = solver.solve(rhs, x, tighter);
    out.report.iterations += more.iterations;
    out.report.seconds += more.seconds;
    ++out.refinements;
    evaluate();
    if (!more.converged && !(out.kirchhoff_residual < imbalance)) {
      x = before;  // no gain: keep what the first solve gave
      evaluate();
      break;
    }
    out.report.residual = more.residual;
    if (!(out.kirchhoff_residual < 0.5 * imbalance)) break;
  }
  // R from the electrode whose current round-off spoils least. A current
  // summed from c (u_i - u_j) carries an error of about eps sum c (|u_i| +
  // |u_j|); next to a low-resistance region the drops are tiny against the
  // potentials (1e-9 V under 1 V at a contrast of 1e9) and that electrode's
  // current is good to only eps x contrast, while the other's is exact.
  auto roundoff = [&](std::size_t e, double I) {
    const PotentialCondition& p = bc.potentials[e];
    const std::vector<std::int64_t>* positions = at.share ? &at.potential_at[e] : nullptr;
    if (!at.held(e))
      return at.ordered_sum(p.elements, positions, [&](std::size_t m) {
               return contact_conductance(net, p, m) * (std::abs(p.value) + std::abs(out.potential[p.elements[m]]));
             }) /
             std::abs(I);
    return at.ordered_sum(p.elements, positions, [&](std::size_t m) {
             const index_t i = p.elements[m];
             double gross = 0.0;
             for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
               const index_t b = g.bond[k];
               gross += net.conductance[b] * (std::abs(out.potential[g.first[b]]) + std::abs(out.potential[g.second[b]]));
             }
             return gross;
           }) /
           std::abs(I);
  };
  if (bc.potentials.size() == 2 && bc.potentials[0].value != bc.potentials[1].value) {
    const double dv = bc.potentials[0].value - bc.potentials[1].value;
    const bool second = roundoff(1, out.electrode_current[1]) < roundoff(0, out.electrode_current[0]);
    out.resistance = out.open_circuit ? std::numeric_limits<double>::infinity()
                     : second         ? -dv / out.electrode_current[1]
                                      : dv / out.electrode_current[0];
  }
  return out;
}
}  // namespace

ElectricSolution solve_electric(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                const ElectricSettings& settings, const std::vector<double>* warm_start) {
  Layout whole;
  whole.end = d.count();
  for (const PotentialCondition& p : bc.potentials) whole.face.push_back(!p.held());
  return solve(d, net, bc, settings, whole, warm_start);
}

ElectricSolution solve_electric(const Subdomain& share, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                const ElectricSettings& settings, const Communicator& ranks,
                                const std::vector<double>* warm_start) {
  Layout here;
  here.begin = share.owned_begin;
  here.end = share.owned_end;
  here.share = &share;
  here.ranks = &ranks;
  const ElectricalConditions local = translate(share, bc, here);
  return solve(share.domain, net, local, settings, here, warm_start);
}

}  // namespace ohm

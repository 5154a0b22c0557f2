#include "electric/electric_solve.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/parallel_for.h"
#include "electric/components.h"

namespace ohm {

FloatingPolicy parse_floating_policy(const std::string& name) {
  if (name == "drop") return FloatingPolicy::drop;
  if (name == "error") return FloatingPolicy::error;
  throw InputError("floating must be \"drop\" or \"error\", got \"" + name + "\"");
}

namespace {
enum Role : char { free_element = 1, fixed_element = 2, floating_element = 0 };

void check_elements(const std::vector<index_t>& elements, std::size_t n, const std::string& what) {
  if (elements.empty()) throw InputError(what + ": the element set is empty");
  for (index_t i : elements)
    if (i < 0 || static_cast<std::size_t>(i) >= n)
      throw InputError(what + ": element " + std::to_string(i) + " does not exist (the domain has " +
                       std::to_string(n) + ")");
}

// 1. Which elements carry an imposed potential, which are free, which float.
// A bond of conductance 0 (broken) joins nothing.
std::vector<char> classify(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                           const ElectricSettings& settings, std::vector<double>& u, ElectricSolution& out) {
  const std::size_t n = d.count();
  std::vector<char> role(n, free_element);
  std::vector<double> imposed(n, std::numeric_limits<double>::quiet_NaN());
  for (const PotentialCondition& p : bc.potentials) {
    check_elements(p.elements, n, "potential '" + p.name + "'");
    if (!std::isfinite(p.value)) throw InputError("potential '" + p.name + "': value must be finite");
    if (!p.held()) {  // a face electrode: its elements stay free, joined to it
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
        throw InputError("element " + std::to_string(i) + " has two imposed potentials (" + std::to_string(imposed[i]) +
                         " and " + std::to_string(p.value) + " V, set '" + p.name + "')");
      role[i] = fixed_element;
      imposed[i] = p.value;
    }
  }
  // Components without an imposed potential float.
  const Components comp = connected_components(d.bonds, n, &net.conductance);
  std::vector<char> anchored(comp.count, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (role[i] == fixed_element) anchored[comp.id[i]] = 1;
  for (const PotentialCondition& p : bc.potentials)
    if (!p.held())
      for (index_t i : p.elements) anchored[comp.id[i]] = 1;
  std::vector<std::size_t> size(comp.count, 0);
  for (std::size_t i = 0; i < n; ++i) ++size[comp.id[i]];
  for (std::size_t c = 0; c < comp.count; ++c)
    if (!anchored[c]) {
      ++out.floating_components;
      out.floating_elements += size[c];
    }
  if (out.floating_components > 0) {
    out.floating_message = std::to_string(out.floating_components) + " connected component(s) with " +
                           std::to_string(out.floating_elements) + " element(s) touch no imposed potential";
    if (settings.floating == FloatingPolicy::error)
      throw InputError("electric: " + out.floating_message + " (floating = \"error\"; use floating = \"drop\" to "
                       "leave them out)");
    for (std::size_t i = 0; i < n; ++i)
      if (!anchored[comp.id[i]]) {
        role[i] = floating_element;
        out.floating_ids.push_back(static_cast<index_t>(i));
      }
  }
  // Open circuit: two electrodes that no component joins.
  if (bc.potentials.size() == 2) {
    std::vector<char> touches(comp.count, 0);
    for (index_t i : bc.potentials[0].elements) touches[comp.id[i]] |= 1;
    for (index_t i : bc.potentials[1].elements) touches[comp.id[i]] |= 2;
    out.open_circuit = std::find(touches.begin(), touches.end(), 3) == touches.end();
  }
  for (const CurrentCondition& c : bc.currents) {
    check_elements(c.elements, n, "current '" + c.name + "'");
    for (index_t i : c.elements)
      if (role[i] == floating_element && c.value != 0)
        throw InputError("current '" + c.name + "': element " + std::to_string(i) +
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
//    (K's diagonal).
std::vector<double> right_hand_side(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                    const std::vector<char>& role, const std::vector<double>& u,
                                    std::vector<double>& emf, std::vector<double>& shift) {
  const std::size_t n = d.count();
  const BondGraph& g = d.bonds;
  std::vector<double> rhs(n, 0.0);
  emf.assign(g.bond_count(), 0.0);
  for (const EmfCondition& e : bc.emfs)
    for (index_t b : e.bonds) {
      if (b < 0 || static_cast<std::size_t>(b) >= g.bond_count())
        throw InputError("emf: bond " + std::to_string(b) + " does not exist (the domain has " +
                         std::to_string(g.bond_count()) + " bonds)");
      emf[b] += e.value;
    }
  for (const CurrentCondition& c : bc.currents)
    for (index_t i : c.elements) rhs[i] += c.value / static_cast<double>(c.elements.size());
  parallel_for(n, [&](std::size_t i) {
    if (role[i] != free_element) {
      rhs[i] = 0.0;
      return;
    }
    double s = rhs[i];
    for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
      const index_t j = g.neighbor[k], b = g.bond[k];
      const double c = net.conductance[b];
      // (A^T C b)_i: -c b where i is the bond's first element, +c b where second.
      s += (g.first[b] == static_cast<index_t>(i) ? -c : c) * emf[b];
      if (role[j] == fixed_element) s += c * u[j];
    }
    rhs[i] = s;
  });
  shift.clear();
  for (const PotentialCondition& p : bc.potentials) {
    if (p.held()) continue;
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
}  // namespace

ElectricSolution solve_electric(const Domain& d, const ElectricalNetwork& net, const ElectricalConditions& bc,
                                const ElectricSettings& settings, const std::vector<double>* warm_start) {
  ElectricSolution out;
  const std::size_t n = d.count();
  const BondGraph& g = d.bonds;
  if (bc.potentials.empty()) throw InputError("electric: no imposed potential (sim:potential{...}): K is singular");

  std::vector<double> u;
  const std::vector<char> role = classify(d, net, bc, settings, u, out);
  std::vector<double> emf, shift;
  const std::vector<double> rhs = right_hand_side(d, net, bc, role, u, emf, shift);

  std::vector<char> free(n);
  for (std::size_t i = 0; i < n; ++i) free[i] = role[i] == free_element;
  const NetworkLaplacian K(g, net.conductance, free, shift, settings.solver.ranks());
  std::vector<double> x(n, 0.0);
  if (warm_start && warm_start->size() == n)
    for (std::size_t i = 0; i < n; ++i)
      if (free[i] && std::isfinite((*warm_start)[i])) x[i] = (*warm_start)[i];
  NetworkSolver solver(K, settings.solver.name);  // set up once for the refinement rounds too
  out.report = solver.solve(rhs, x, settings.solver);
  if (!out.report.converged)
    throw InputError("electric: solver '" + out.report.solver + "' failed: " + out.report.failure + " (residual " +
                     std::to_string(out.report.residual) + ", tolerance " + std::to_string(settings.solver.tolerance) +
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
    auto leaving_one = [&](index_t i) {
      double total = 0.0;
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const index_t b = g.bond[k];
        total += g.first[b] == i ? out.current[b] : -out.current[b];
      }
      return total;
    };
    auto leaving = [&](const std::vector<index_t>& elements) {
      double total = 0.0;
      for (index_t i : elements) total += leaving_one(i);
      return total;
    };
    // Kirchhoff's current law at the free elements, as solved: what
    // current conditions and face electrodes inject.
    std::vector<double> injected(n, 0.0);
    for (const CurrentCondition& c : bc.currents)
      for (index_t i : c.elements) injected[i] += c.value / static_cast<double>(c.elements.size());
    out.electrode_current.clear();
    out.contact_power.clear();
    for (const PotentialCondition& p : bc.potentials) {
      if (p.held()) {
        out.electrode_current.push_back(leaving(p.elements));
        continue;
      }
      // A face electrode: its current enters through the elements' contacts.
      if (out.contact_power.empty()) out.contact_power.assign(n, 0.0);
      double total = 0.0;
      for (std::size_t m = 0; m < p.elements.size(); ++m) {
        const index_t i = p.elements[m];
        const double c = contact_conductance(net, p, m), drop = p.value - out.potential[i];
        total += c * drop;
        injected[i] += c * drop;
        out.contact_power[i] += c * drop * drop;
      }
      out.electrode_current.push_back(total);
    }
    double imbalance = 0.0, scale = 0.0;
  #pragma omp parallel for schedule(static) reduction(max : imbalance)
    for (std::size_t i = 0; i < n; ++i)
      if (role[i] == free_element)
        imbalance = std::max(imbalance, std::abs(leaving_one(static_cast<index_t>(i)) - injected[i]));
    for (double I : out.electrode_current) scale = std::max(scale, std::abs(I));
    for (const CurrentCondition& c : bc.currents) scale = std::max(scale, std::abs(c.value));
    out.kirchhoff_residual = scale > 0 ? imbalance / scale : imbalance;
    out.injected_potential.clear();
    for (const CurrentCondition& c : bc.currents) {
      double mean = 0.0;
      for (index_t i : c.elements) mean += out.potential[i];
      out.injected_potential.push_back(mean / static_cast<double>(c.elements.size()));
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
  SolverSettings tighter = settings.solver;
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
  auto roundoff = [&](const PotentialCondition& p, double I) {
    double gross = 0.0;
    for (std::size_t m = 0; m < p.contact.size(); ++m)
      gross += contact_conductance(net, p, m) * (std::abs(p.value) + std::abs(out.potential[p.elements[m]]));
    if (!p.held()) return gross / std::abs(I);
    for (index_t i : p.elements)
      for (std::int64_t k = g.offset[i]; k < g.offset[i + 1]; ++k) {
        const index_t b = g.bond[k];
        gross += net.conductance[b] * (std::abs(out.potential[g.first[b]]) + std::abs(out.potential[g.second[b]]));
      }
    return gross / std::abs(I);
  };
  if (bc.potentials.size() == 2 && bc.potentials[0].value != bc.potentials[1].value) {
    const double dv = bc.potentials[0].value - bc.potentials[1].value;
    const bool second = roundoff(bc.potentials[1], out.electrode_current[1]) <
                        roundoff(bc.potentials[0], out.electrode_current[0]);
    out.resistance = out.open_circuit ? std::numeric_limits<double>::infinity()
                     : second         ? -dv / out.electrode_current[1]
                                      : dv / out.electrode_current[0];
  }
  return out;
}

}  // namespace ohm

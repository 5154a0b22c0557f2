// Distributed runs give the one-rank answer (issue 7, point 4). Run under
// mpirun with any rank count: every rank builds the same domains, solves
// once on all ranks together (Communicator::world) and once alone
// (Communicator::self), and compares. Checked on each domain:
//   - potentials, bond currents, electrode currents and R: the same bits
//     (the design promises bit-for-bit equality: whole reduction blocks per
//     rank, rows summed in the same order), and within 1e-10 relative, the
//     requirement;
//   - implicit heat steps and the steady state: the same bits;
//   - explicit heat steps exchanging only the halo, then gathered: the same bits;
//   - inconsistent inputs (one rank's conductances differ) are refused on
//     every rank with a message, not left to hang;
//   - a domain scattered from rank 0 (parallel/distributed_domain.h): each
//     rank receives the share it would cut from the whole domain, field for
//     field; made whole again, every rank holds the domain rank 0 sent; a
//     material set afterwards reaches the whole domain and the shares alike;
//   - each rank's share of the domain (parallel/subdomain.h): its halo
//     brings every ghost its owner's value, and has the ghosts and
//     messages of the halo built from the whole domain; a CG on the shares
//     (each rank's network built on its share alone) gives the one-rank
//     potentials, ghosts included, bit for bit, and ssor-cg, amg-cg and
//     deflated-ssor-cg (on the whole domain's cells, made on the shares)
//     the bits they give on the whole domain's rows on the same ranks;
//     ssor-cg with each rank's rows cut into parts of 64 rows and their
//     separator gives on the shares the bits of the whole domain's rows,
//     on one thread or two (sharing even these short loops), and cg's potentials to the tolerance, and so
//     does deflated-ssor-cg on those parts;
//     deflated-ssor-cg on all ranks (cells or aggregates grown from the
//     graph) has one rank's aggregates and agrees with one rank to the
//     tolerance, in few more iterations than one rank's, also where a
//     share holds no element (its collectives taken by every rank); the connected components
//     found on the shares are the one-rank ones, with bonds cut so that
//     components cross ranks and single elements float; the whole
//     electrical solve on the shares (held and face electrodes, an
//     imposed current, EMFs, floating elements dropped) gives the one-rank
//     potentials, currents, electrode currents, R and Kirchhoff residual,
//     bit for bit; and heat conduction on the shares (explicit steps
//     exchanging ghosts, implicit steps, the steady state, the stored heat
//     and the step limit) gives the one-rank temperatures bit for bit.
// Exit 0 when every rank passed; rank 0 prints the summary.
#include <mpi.h>
#include <omp.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/parallel_for.h"
#include "electric/components.h"
#include "electric/electric_solve.h"
#include "electric/deflation.h"
#include "electric/face_electrode.h"
#include "electric/ssor_cg.h"
#include "geometry/box.h"
#include "geometry/cylinder.h"
#include "packing/compaction.h"
#include "packing/lattice.h"
#include "parallel/communicator.h"
#include "parallel/distributed_domain.h"
#include "parallel/halo.h"
#include "parallel/subdomain.h"
#include "thermal/heat_conduction.h"
#include "../unit/test_domains.h"

using namespace ohm;

namespace {
int failures = 0;
int rank = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "rank %d: FAILED: %s\n", rank, what.c_str());
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Largest |a - b| over finite entries, relative to the largest |b|.
double relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double diff = 0, scale = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(b[i])) {
      if (std::isfinite(a[i])) return INFINITY;
      continue;
    }
    diff = std::max(diff, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return scale > 0 ? diff / scale : diff;
}

void compare(const std::vector<double>& distributed, const std::vector<double>& alone, const std::string& what) {
  check(relative_difference(distributed, alone) <= 1e-10, what + ": within 1e-10 of the one-rank result");
  check(same_bits(distributed, alone), what + ": the same bits as the one-rank result");
}

Domain small_packing() {
  PackParameters p;
  p.shape = std::make_shared<Cylinder>(Vec3::Zero(), 2, 1e-3, 5e-3);
  p.count = 1000;
  p.seed = 3;
  p.material.resistivity = 0.73e-6;
  p.material.density = 7900;
  p.material.specific_heat = 500;
  p.material.conductivity = 15;
  p.progress = false;
  return pack(p).domain;
}

// A halo exchange on this rank's share: each rank sets its owned elements to
// a value of their global index, and after the exchange every ghost must
// hold its owner's value; the ghosts and message sizes must be those of the
// halo built on the whole domain's graph.
void check_share_halo(const Domain& d, const std::string& name) {
  const Communicator& all = Communicator::world();
  const Partition p = all.partition(d.count());
  const Subdomain s = extract_subdomain(d, p, all.rank());
  const Halo share(s, all), whole(d.bonds, p, all);
  auto value = [](index_t i) { return std::sin(0.37 * i) + 1e-3 * i; };
  std::vector<double> x(s.element.size(), NAN);
  for (std::size_t l = s.owned_begin; l < s.owned_end; ++l) x[l] = value(s.element[l]);
  share.begin_exchange(x);
  share.finish_exchange(x);
  bool all_ghosts = true;
  for (std::size_t l = 0; l < x.size(); ++l) all_ghosts = all_ghosts && x[l] == value(s.element[l]);
  check(all_ghosts, name + ": the share's halo brings every ghost its owner's value");
  check(share.ghosts() == whole.ghosts() && share.values_sent() == whole.values_sent() &&
            share.partners() == whole.partners(),
        name + ": the share's halo has the whole domain's ghosts and messages");
  bool same_slots = share.ghosts() == s.ghosts();
  for (std::size_t l = 0; l < s.element.size(); ++l) same_slots = same_slots && share.local(s.element[l]) == static_cast<std::int64_t>(l);
  check(same_slots, name + ": the share's halo numbers elements as the share does");
}

bool same_bits_at(const std::vector<double>& here, const std::vector<double>& whole, const std::vector<index_t>& map) {
  if (here.size() != map.size()) return false;
  for (std::size_t l = 0; l < map.size(); ++l)
    if (std::bit_cast<std::uint64_t>(here[l]) != std::bit_cast<std::uint64_t>(whole[map[l]])) return false;
  return true;
}

// The free-element system of 1 V across the end faces (no floating part).
struct EndFaces {
  std::vector<char> free;
  std::vector<double> rhs;
  EndFaces(const Domain& d, const ElectricalNetwork& net) : free(d.count(), 1), rhs(d.count(), 0.0) {
    std::vector<double> imposed(d.count(), 0.0);
    for (index_t i : face_elements(d, Face::zmin, 3.0).elements) free[i] = 0, imposed[i] = 1.0;
    for (index_t i : face_elements(d, Face::zmax, 3.0).elements) free[i] = 0;
    const BondGraph& g = d.bonds;
    for (std::size_t i = 0; i < d.count(); ++i)
      for (std::int64_t k = g.offset[i]; free[i] && k < g.offset[i + 1]; ++k)
        if (!free[g.neighbor[k]]) rhs[i] += net.conductance[g.bond[k]] * imposed[g.neighbor[k]];
  }
};

void check_share_cg(const Domain& d, const std::string& name) {
  const Communicator& all = Communicator::world();
  const TableSurfaces surfaces(terreros_table());
  const ElectricalNetwork net = build_network(d, surfaces);
  const EndFaces system(d, net);
  SolverSettings cg;
  cg.name = "cg";
  cg.tolerance = 1e-10;
  const NetworkLaplacian alone(d.bonds, net.conductance, system.free);
  std::vector<double> x(d.count(), 0.0);
  const SolveReport a = solve_network(alone, system.rhs, x, cg);
  // Each rank: its share, its network built there, its rows solved together.
  const Subdomain s = extract_subdomain(d, all.partition(d.count()), all.rank());
  const ElectricalNetwork local = build_network(s.domain, surfaces);
  std::vector<char> free(s.element.size());
  std::vector<double> rhs(s.element.size()), u(s.element.size(), 0.0);
  for (std::size_t l = 0; l < s.element.size(); ++l) {
    free[l] = system.free[s.element[l]];
    rhs[l] = system.rhs[s.element[l]];
  }
  const NetworkLaplacian shared(s, local.conductance, free, {}, all);
  const SolveReport t = solve_network(shared, rhs, u, cg);
  check(t.converged && same_bits_at(u, x, s.element),
        name + ": cg on the shares gives the one-rank potentials, ghosts included, bit for bit");
  check(t.iterations == a.iterations, name + ": cg on the shares takes the one-rank iterations");
  check(same_bits({t.residual, t.residual_floor}, {a.residual, a.residual_floor}),
        name + ": b - K x and its round-off floor, measured on the shares: the one-rank figures, bit for bit");
  // ssor-cg and amg-cg: their blocks and hierarchy follow the ranks, so the
  // shares give the bits each gives on the whole domain's rows on the same
  // ranks (hypre gets the same rows, numbered over the ranks).
  // deflated-ssor-cg: on the cells of the whole domain, made on the shares
  // by their ranks together (the same cells, the grid's reductions being
  // exact), the same aggregates, the same coarse sums.
  const NetworkLaplacian together(d.bonds, net.conductance, system.free, {}, all);
  const std::vector<std::int32_t> cells = coarse_cells(d, 64), share_cells = coarse_cells(s, 64, all);
  bool same_cells = true;
  for (std::size_t l = 0; l < s.element.size(); ++l) same_cells &= share_cells[l] == cells[s.element[l]];
  check(same_cells, name + ": the cells made on the shares are the whole domain's, ghosts included");
  for (const char* solver : {"ssor-cg", "amg-cg", "deflated-ssor-cg"}) {
    SolverSettings settings = cg, settings_here = cg;
    settings.name = settings_here.name = solver;
    settings.coarse_cells = &cells;
    settings_here.coarse_cells = &share_cells;
    std::vector<double> on_rows(d.count(), 0.0), on_shares(s.element.size(), 0.0);
    const SolveReport w = solve_network(together, system.rhs, on_rows, settings);
    const SolveReport r = solve_network(shared, rhs, on_shares, settings_here);
    check(r.converged && same_bits_at(on_shares, on_rows, s.element) && r.iterations == w.iterations,
          name + ": " + solver + " on the shares gives the bits it gives on the whole domain's rows (" +
              std::to_string(r.iterations) + " iterations)");
  }
  // ssor-cg's parts on each rank (ssor_cg.h; parts of 64 rows here, where
  // the automatic count cuts from 2^15): each rank's rows in parts and
  // their separator, the couplings to other ranks' rows applied after the
  // backward sweep (E). The shares give the bits of the whole domain's
  // rows, on one thread or two, and x agrees with cg's.
  {
    SolverSettings ssor = cg;
    ssor.name = "ssor-cg";
    const double omega = relaxation_for(together, ssor);
    const SsorSystem parts_on_rows(together, omega, 64), parts_on_share(shared, omega, 64);
    const std::size_t rows = together.size();
    check(parts_on_rows.blocks() == parts_on_share.blocks() && parts_on_rows.blocks() == SsorSystem::parts_for(rows, 64) + 1 &&
              parts_on_rows.separated() && rows >= 128,
          name + ": each rank's rows cut into " + std::to_string(parts_on_rows.blocks() - 1) +
              " parts of 64 rows and a separator, on the shares as on the whole domain's rows");
    std::vector<double> x_rows(d.count(), 0.0), x_share(s.element.size(), 0.0), x_two(s.element.size(), 0.0);
    const SolveReport w = ssor_cg(parts_on_rows, together, system.rhs, x_rows, ssor);
    const SolveReport r = ssor_cg(parts_on_share, shared, rhs, x_share, ssor);
    const int threads = omp_get_max_threads();
    omp_set_num_threads(2);
    SolveReport r2;
    {
      const ShareEveryLoop shared_loops;  // the parts on two threads, short as they are here
      r2 = ssor_cg(parts_on_share, shared, rhs, x_two, ssor);
    }
    omp_set_num_threads(threads);
    check(w.converged && r.converged && r2.converged && same_bits_at(x_share, x_rows, s.element) &&
              same_bits(x_two, x_share) && r.iterations == w.iterations && r2.iterations == w.iterations,
          name + ": ssor-cg in parts on each rank: the shares give the bits of the whole domain's rows, on one "
                 "thread or two (" + std::to_string(w.iterations) + " iterations)");
    check(relative_difference(x_rows, x) <= 1e-8,
          name + ": ssor-cg in parts on each rank agrees with cg to the tolerance (" +
              std::to_string(relative_difference(x_rows, x)) + ")");
    // deflated-ssor-cg on the same parts, with the whole domain's cells.
    SsorSystem deflated_on_rows(together, omega, 64), deflated_on_share(shared, omega, 64);
    deflated_on_rows.deflate(together, 64, &cells);
    deflated_on_share.deflate(shared, 64, &share_cells);
    std::vector<double> f_rows(d.count(), 0.0), f_share(s.element.size(), 0.0);
    const SolveReport fw = ssor_cg(deflated_on_rows, together, system.rhs, f_rows, ssor);
    const SolveReport fr = ssor_cg(deflated_on_share, shared, rhs, f_share, ssor);
    check(fw.converged && fr.converged && fw.aggregates > 1 && same_bits_at(f_share, f_rows, s.element) &&
              fr.iterations == fw.iterations &&
              relative_difference(f_rows, x) <= 1e-8,
          name + ": deflated-ssor-cg in parts on each rank: the shares give the bits of the whole domain's rows, and cg's "
                 "potentials to the tolerance (" + std::to_string(fw.iterations) + " iterations against " +
              std::to_string(w.iterations) + ")");
  }
  // Without cells the aggregates grow from the graph, over the whole
  // domain on every rank as on one: the same ones, and x to the tolerance.
  SolverSettings grown = cg;
  grown.name = "deflated-ssor-cg";
  grown.tolerance = 1e-12;
  std::vector<double> x_rows(d.count(), 0.0), x_alone(d.count(), 0.0);
  const SolveReport g_rows = solve_network(together, system.rhs, x_rows, grown);
  const SolveReport g_alone = solve_network(alone, system.rhs, x_alone, grown);
  check(g_rows.converged && g_rows.aggregates == g_alone.aggregates && g_alone.aggregates > 1 &&
            relative_difference(x_rows, x_alone) <= 1e-9,
        name + ": deflated-ssor-cg with aggregates grown from the graph: one rank's aggregates (" +
            std::to_string(g_rows.aggregates) + ") on all ranks, and its x to the tolerance");
}

void check_share_components(const Domain& d, const std::string& name) {
  const Communicator& all = Communicator::world();
  const BondGraph& g = d.bonds;
  // Bonds cut across the planes z = 1.2 and 3.4 mm and around every 97th
  // element: slabs, each crossing several ranks, and floating singles.
  std::vector<double> conducts(g.bond_count(), 1.0);
  auto crosses = [&](index_t i, index_t j, double z) { return (d.z[i] < z) != (d.z[j] < z); };
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    const index_t i = g.first[b], j = g.second[b];
    if (crosses(i, j, 1.2e-3) || crosses(i, j, 3.4e-3) || i % 97 == 0 || j % 97 == 0) conducts[b] = 0.0;
  }
  const Components alone = connected_components(g, d.count(), &conducts);
  std::vector<std::int64_t> smallest(alone.count, -1);
  for (std::size_t i = 0; i < d.count(); ++i)
    if (smallest[alone.id[i]] < 0) smallest[alone.id[i]] = static_cast<std::int64_t>(i);
  const Subdomain s = extract_subdomain(d, all.partition(d.count()), all.rank());
  std::vector<double> conducts_here(s.bond.size());
  for (std::size_t b = 0; b < s.bond.size(); ++b) conducts_here[b] = conducts[s.bond[b]];
  const Halo halo(s, all);
  const ShareComponents shared = share_components(s, &halo, all, &conducts_here);
  bool same = shared.label.size() == s.element.size();
  for (std::size_t l = 0; same && l < s.element.size(); ++l) same = shared.label[l] == smallest[alone.id[s.element[l]]];
  check(same, name + ": the components found on the shares are the one-rank ones (" + std::to_string(alone.count) +
                  " components, " + std::to_string(shared.rounds) + " label rounds)");
  check(alone.count > 3, name + ": the cut domain has slabs and floating elements");
  check(!all.distributed() || shared.rounds >= 2, name + ": the labels took more than one round to settle");
}

// Bonds of every 97th element broken (conductance 0): floating singles.
void cut_loose(ElectricalNetwork& net, const BondGraph& g, const std::vector<index_t>* global_element) {
  for (std::size_t b = 0; b < g.bond_count(); ++b) {
    const index_t i = global_element ? (*global_element)[g.first[b]] : g.first[b];
    const index_t j = global_element ? (*global_element)[g.second[b]] : g.second[b];
    if (i % 97 == 0 || j % 97 == 0) net.conductance[b] = 0.0;
  }
}

void check_share_electric(const Domain& d, const std::string& name, bool face) {
  const Communicator& all = Communicator::world();
  const TableSurfaces surfaces(terreros_table());
  const std::string what = name + (face ? ", face electrodes" : ", held electrodes");
  ElectricalNetwork net = build_network(d, surfaces);
  cut_loose(net, d.bonds, nullptr);
  ElectricalConditions bc;
  const std::vector<index_t> top = face_elements(d, Face::zmin, 3.0).elements;
  const std::vector<index_t> bottom = face_elements(d, Face::zmax, 3.0).elements;
  if (face) {
    bc.potentials.push_back(face_electrode(d, surfaces, top, Face::zmin, 1.0, "top"));
    bc.potentials.push_back(face_electrode(d, surfaces, bottom, Face::zmax, 0.0, "bottom"));
  } else {
    bc.potentials.push_back({"top", top, 1.0});
    bc.potentials.push_back({"bottom", bottom, 0.0});
  }
  CurrentCondition injected{"core", {}, 2e-3};
  for (std::size_t i = 0; i < d.count(); ++i)
    if (std::abs(d.z[i] - 1.5e-3) < 0.4e-3 && d.x[i] * d.x[i] + d.y[i] * d.y[i] < 0.25e-6 && i % 97 != 0)
      injected.elements.push_back(static_cast<index_t>(i));
  bc.currents.push_back(injected);
  EmfCondition emf{{}, 1e-2};
  for (std::size_t b = 0; b < d.bond_count(); b += 50) emf.bonds.push_back(static_cast<index_t>(b));
  bc.emfs.push_back(emf);
  ElectricSettings cg;
  cg.solver.name = "cg";
  cg.solver.tolerance = 1e-10;
  const ElectricSolution a = solve_electric(d, net, bc, cg);
  // Each rank: its share and the network built on it alone.
  const Subdomain s = extract_subdomain(d, all.partition(d.count()), all.rank());
  ElectricalNetwork local = build_network(s.domain, surfaces);
  cut_loose(local, s.domain.bonds, &s.element);
  const ElectricSolution t = solve_electric(s, local, bc, cg, all);
  check(same_bits_at(t.potential, a.potential, s.element), what + ": potentials on the shares, ghosts included");
  check(same_bits_at(t.current, a.current, s.bond) && same_bits_at(t.voltage_drop, a.voltage_drop, s.bond),
        what + ": bond currents and voltage drops on the shares");
  check(same_bits(t.electrode_current, a.electrode_current) && same_bits({t.resistance}, {a.resistance}),
        what + ": electrode currents and R on the shares (R = " + std::to_string(t.resistance) + ")");
  check(same_bits(t.injected_potential, a.injected_potential) &&
            same_bits({t.kirchhoff_residual}, {a.kirchhoff_residual}),
        what + ": injected potential and Kirchhoff residual on the shares");
  check(t.floating_components == a.floating_components && t.floating_elements == a.floating_elements &&
            t.floating_ids == a.floating_ids && a.floating_components > 5,
        what + ": floating components on the shares (" + std::to_string(a.floating_components) + ")");
  check(t.report.iterations == a.report.iterations && t.refinements == a.refinements,
        what + ": the same iterations and refinement rounds on the shares");
  if (face) check(same_bits_at(t.contact_power, a.contact_power, s.element), what + ": contact power on the shares");
  // ssor-cg sweeps in slabs across the field (sweep_order.h), placed from
  // minima and maxima over the ranks: the shares give the bits of the whole
  // domain's rows on the same ranks, and its order is the one chosen there.
  ElectricSettings ssor = cg, ssor_on_rows = cg;
  ssor.solver.name = ssor_on_rows.solver.name = "ssor-cg";
  ssor_on_rows.solver.communicator = &all;
  const ElectricSolution on_rows = solve_electric(d, net, bc, ssor_on_rows);
  const ElectricSolution on_shares = solve_electric(s, local, bc, ssor, all);
  check(same_bits_at(on_shares.potential, on_rows.potential, s.element) &&
            on_shares.report.iterations == on_rows.report.iterations &&
            same_bits({on_shares.report.relaxation}, {on_rows.report.relaxation}),
        what + ": ssor-cg on the shares gives the bits of the whole domain's rows (" +
            std::to_string(on_shares.report.iterations) + " iterations)");
  check(std::abs(on_shares.resistance - a.resistance) <= 1e-8 * a.resistance,
        what + ": ssor-cg's R on the shares agrees with cg's to the tolerance");
  // deflated-ssor-cg deflates on the whole domain's cells, made on the
  // shares by their ranks together: again the bits of the whole domain's
  // rows, with its aggregates.
  ElectricSettings deflated = ssor, deflated_on_rows = ssor_on_rows;
  deflated.solver.name = deflated_on_rows.solver.name = "deflated-ssor-cg";
  deflated.solver.aggregate_rows = deflated_on_rows.solver.aggregate_rows = 64;
  const ElectricSolution f_rows = solve_electric(d, net, bc, deflated_on_rows);
  const ElectricSolution f_shares = solve_electric(s, local, bc, deflated, all);
  check(same_bits_at(f_shares.potential, f_rows.potential, s.element) &&
            f_shares.report.iterations == f_rows.report.iterations &&
            f_shares.report.aggregates == f_rows.report.aggregates && f_rows.report.aggregates > 1,
        what + ": deflated-ssor-cg on the shares gives the bits of the whole domain's rows (" +
            std::to_string(f_shares.report.iterations) + " iterations, " + std::to_string(f_shares.report.aggregates) +
            " aggregates)");
  check(std::abs(f_shares.resistance - a.resistance) <= 1e-8 * a.resistance,
        what + ": deflated-ssor-cg's R on the shares agrees with cg's to the tolerance");
  // The share's fields made whole on every rank: the one-rank fields.
  check(same_bits(whole_element_field(s, t.potential, all), a.potential) &&
            same_bits(whole_bond_field(s, t.current, all), a.current) &&
            same_bits(whole_bond_field(s, share_bond_field(s, a.voltage_drop), all), a.voltage_drop),
        what + ": potentials and bond currents gathered from the shares");
  // An EMF on a bond past the whole domain's last: refused on every rank as
  // on the whole domain, though no share holds that bond.
  ElectricalConditions wrong = bc;
  wrong.emfs.push_back({{static_cast<index_t>(d.bond_count())}, 1.0});
  auto refusal = [](auto&& solve) {
    try {
      solve();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string whole_message = refusal([&] { solve_electric(d, net, wrong, cg); });
  const std::string share_message = refusal([&] { solve_electric(s, local, wrong, cg, all); });
  check(share_message == whole_message && whole_message.find("does not exist") != std::string::npos,
        what + ": an EMF on a bond that does not exist is refused on the shares (\"" + share_message + "\")");
}

void check_share_thermal(const Domain& d, const std::string& name) {
  const Communicator& all = Communicator::world();
  const TableSurfaces surfaces(terreros_table());
  ThermalConditions bc;
  bc.fixed.push_back({"cold end", face_elements(d, Face::zmin, 3.0).elements, 293.15});
  HeatFluxCondition flux{"core", {}, 5.0};
  for (std::size_t i = 0; i < d.count(); ++i)
    if (std::abs(d.z[i] - 3.5e-3) < 0.4e-3 && d.x[i] * d.x[i] + d.y[i] * d.y[i] < 0.25e-6)
      flux.elements.push_back(static_cast<index_t>(i));
  bc.fluxes.push_back(flux);
  // W, a Joule-like field, on the components a fixed temperature reaches
  // (a rattler heated would have no steady state).
  const Components parts = connected_components(d.bonds, d.count());
  std::vector<char> reached(parts.count, 0);
  for (index_t i : bc.fixed[0].elements) reached[parts.id[i]] = 1;
  auto power = [&](index_t i) { return reached[parts.id[i]] ? 1e-3 * (1.5 + std::sin(0.37 * i)) : 0.0; };
  SolverSettings cg;
  cg.name = "cg";
  cg.tolerance = 1e-10;
  struct Run {
    std::vector<double> after_explicit, after_implicit, steady;
    double limit = 0, heat = 0;
  };
  // The sources on h's elements (global: their indices on a share).
  auto sources = [&](const HeatConduction& h, const std::vector<index_t>* global) {
    std::vector<double> P(h.free().size());
    for (std::size_t l = 0; l < P.size(); ++l) P[l] = power(global ? (*global)[l] : static_cast<index_t>(l));
    return h.sources(P);
  };
  auto run = [&](const HeatConduction& h, const std::vector<index_t>* global) {
    Run r;
    std::vector<double> T(h.free().size(), 400.0);
    const std::vector<double> Q = sources(h, global);
    h.impose(T);
    r.limit = h.explicit_step_limit();
    for (int k = 0; k < 10; ++k) h.step_explicit(T, Q, 0.9 * r.limit);
    r.after_explicit = T;
    for (int k = 0; k < 3; ++k) h.step_implicit(T, Q, 50 * r.limit, cg);
    r.after_implicit = T;
    r.heat = h.stored_heat(T);
    h.steady(T, Q, cg);
    r.steady = T;
    return r;
  };
  const HeatConduction whole(d, build_thermal_network(d, surfaces), bc);
  const Run a = run(whole, nullptr);
  const Subdomain s = extract_subdomain(d, all.partition(d.count()), all.rank());
  const HeatConduction shared(s, build_thermal_network(s.domain, surfaces), bc, all);
  const Run t = run(shared, &s.element);
  check(same_bits({t.limit}, {a.limit}), name + ": the explicit step limit on the shares");
  check(same_bits_at(t.after_explicit, a.after_explicit, s.element), name + ": explicit heat steps on the shares, ghosts included");
  check(same_bits_at(t.after_implicit, a.after_implicit, s.element), name + ": implicit heat steps on the shares");
  check(same_bits({t.heat}, {a.heat}), name + ": the stored heat on the shares");
  check(same_bits_at(t.steady, a.steady, s.element), name + ": the steady state on the shares");
  check(relative_difference(a.after_explicit, std::vector<double>(d.count(), 400.0)) > 1e-3,
        name + ": the heat steps changed the temperatures");
  // ssor-cg sweeps heat conduction in slabs (here along the longest
  // extent: one fixed temperature), placed from minima and maxima over the
  // ranks; its blocks follow the ranks, so the steady state on the shares
  // agrees with the whole domain's to the tolerance, not to the bit.
  SolverSettings ssor = cg;
  ssor.name = "ssor-cg";
  auto steady_with = [&](const HeatConduction& h, const std::vector<index_t>* global) {
    std::vector<double> T(h.free().size(), 400.0);
    h.impose(T);
    const SolveReport r = h.steady(T, sources(h, global), ssor);
    return std::pair{T, r};
  };
  const auto [T_whole, r_whole] = steady_with(whole, nullptr);
  const auto [T_share, r_share] = steady_with(shared, &s.element);
  std::vector<double> whole_at(s.element.size());
  for (std::size_t l = 0; l < s.element.size(); ++l) whole_at[l] = T_whole[s.element[l]];
  check(r_whole.converged && r_share.converged, name + ": ssor-cg's thermal steady state converges, whole and on the shares");
  check(relative_difference(T_share, whole_at) <= 1e-8,
        name + ": ssor-cg's thermal steady state on the shares agrees with the whole domain's (" +
            std::to_string(relative_difference(T_share, whole_at)) + ")");
  check(relative_difference(T_whole, a.steady) <= 1e-8, name + ": ssor-cg's thermal steady state agrees with cg's");
  // The same deflated (the whole domain's cells, made on the shares by
  // their ranks together).
  ssor.name = "deflated-ssor-cg";
  ssor.aggregate_rows = 64;
  const auto [D_whole, d_whole] = steady_with(whole, nullptr);
  const auto [D_share, d_share] = steady_with(shared, &s.element);
  for (std::size_t l = 0; l < s.element.size(); ++l) whole_at[l] = D_whole[s.element[l]];
  check(d_whole.converged && d_share.converged && d_share.aggregates == d_whole.aggregates && d_whole.aggregates > 1,
        name + ": deflated-ssor-cg's thermal steady state converges, whole and on the shares, on the same aggregates");
  check(relative_difference(D_share, whole_at) <= 1e-8 && relative_difference(D_whole, a.steady) <= 1e-8,
        name + ": deflated-ssor-cg's thermal steady state on the shares agrees with the whole domain's and with cg's (" +
            std::to_string(relative_difference(D_share, whole_at)) + ")");
}

// A 320-element bar: two reduction blocks, so on 3 ranks one rank's share
// holds no element and no bond. Every collective must still be taken by
// every rank: the electrical solve with face electrodes, the whole fields
// gathered, heat steps and the steady state, all the one-rank bits.
void check_scattered(const Domain& d, const std::string& name);

void check_empty_share() {
  const Communicator& all = Communicator::world();
  LatticeParameters p;
  p.shape = std::make_shared<Box>(Vec3(0, 0, 0), Vec3(4e-4, 4e-4, 2e-3));
  p.spacing = 1e-4;
  p.arrangement = Arrangement::cubic;
  p.material.resistivity = 0.73e-6;
  p.material.density = 7900;
  p.material.specific_heat = 500;
  p.material.conductivity = 15;
  const Domain d = make_lattice(p);
  const Subdomain s = extract_subdomain(d, all.partition(d.count()), all.rank());
  const std::string name = "320-element bar (" + std::to_string(s.owned()) + " elements here)";
  check_scattered(d, name);
  const TableSurfaces surfaces(terreros_table());
  ElectricalConditions bc;
  const std::vector<index_t> top = face_elements(d, Face::zmin).elements, bottom = face_elements(d, Face::zmax).elements;
  bc.potentials.push_back(face_electrode(d, surfaces, top, Face::zmin, 1.0, "top"));
  bc.potentials.push_back(face_electrode(d, surfaces, bottom, Face::zmax, 0.0, "bottom"));
  ElectricSettings cg;
  cg.solver.name = "cg";
  cg.solver.tolerance = 1e-10;
  const ElectricSolution a = solve_electric(d, build_network(d, surfaces), bc, cg);
  const ElectricSolution t = solve_electric(s, build_network(s.domain, surfaces), bc, cg, all);
  check(same_bits(whole_element_field(s, t.potential, all), a.potential) &&
            same_bits(whole_bond_field(s, t.current, all), a.current) &&
            same_bits(whole_element_field(s, t.contact_power, all), a.contact_power) &&
            same_bits({t.resistance}, {a.resistance}),
        name + ": potentials, currents, contact power and R gathered from the shares");
  ThermalConditions tc;
  tc.fixed.push_back({"cold", top, 293.15});
  tc.fluxes.push_back({"hot", bottom, 0.5});
  SolverSettings solver;
  solver.name = "cg";
  solver.tolerance = 1e-10;
  auto run = [&](const HeatConduction& h) {
    std::vector<double> T(h.free().size(), 300.0);
    const std::vector<double> Q = h.sources({});
    h.impose(T);
    for (int k = 0; k < 5; ++k) h.step_explicit(T, Q, 0.9 * h.explicit_step_limit(), all);
    std::vector<double> steady = T;
    h.steady(steady, Q, solver);
    return std::pair{T, steady};
  };
  const HeatConduction whole(d, build_thermal_network(d, surfaces), tc);
  const HeatConduction shared(s, build_thermal_network(s.domain, surfaces), tc, all);
  const auto [T_whole, steady_whole] = run(whole);
  const auto [T_share, steady_share] = run(shared);
  check(same_bits(whole_element_field(s, T_share, all), T_whole) &&
            same_bits(whole_element_field(s, steady_share, all), steady_whole),
        name + ": explicit steps and the steady state on the shares");
  // deflated-ssor-cg with a share that holds nothing: its collectives (the
  // cells, the coarse matrix, the coarse sums) taken by every rank, twice
  // (the cells are made once and kept), and the answer cg's to the tolerance.
  ElectricSettings deflated = cg;
  deflated.solver.name = "deflated-ssor-cg";
  deflated.solver.aggregate_rows = 16;
  const ElectricSolution f = solve_electric(s, build_network(s.domain, surfaces), bc, deflated, all);
  check(f.report.converged && f.report.aggregates > 1 && std::abs(f.resistance / a.resistance - 1) <= 1e-8,
        name + ": deflated-ssor-cg on the shares (" + std::to_string(f.report.aggregates) + " aggregates): cg's R");
  SolverSettings deflated_heat = solver;
  deflated_heat.name = "deflated-ssor-cg";
  deflated_heat.aggregate_rows = 16;
  std::vector<double> T_twice(shared.free().size(), 300.0);
  shared.impose(T_twice);
  for (int k = 0; k < 2; ++k) shared.step_implicit(T_twice, shared.sources({}), 1e-3, deflated_heat);
  std::vector<double> T_cg(whole.free().size(), 300.0);
  whole.impose(T_cg);
  for (int k = 0; k < 2; ++k) whole.step_implicit(T_cg, whole.sources({}), 1e-3, solver);
  check(relative_difference(whole_element_field(s, T_twice, all), T_cg) <= 1e-8,
        name + ": two implicit heat steps with deflated-ssor-cg on the shares: cg's temperatures");
}

template <class T>
bool same_vector(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every field a domain carries between ranks, and its adjacency.
bool same_domain(const Domain& a, const Domain& b) {
  bool materials = a.materials.size() == b.materials.size();
  for (std::size_t k = 0; materials && k < a.materials.size(); ++k) {
    materials = a.materials[k].name == b.materials[k].name;
    for (const MaterialProperty& p : material_properties)
      materials = materials && same_bits({a.materials[k].*p.member}, {b.materials[k].*p.member});
  }
  return materials && same_vector(a.x, b.x) && same_vector(a.y, b.y) && same_vector(a.z, b.z) &&
         same_vector(a.radius, b.radius) && same_vector(a.material, b.material) &&
         same_vector(a.bonds.first, b.bonds.first) && same_vector(a.bonds.second, b.bonds.second) &&
         same_vector(a.bonds.length, b.bonds.length) && same_vector(a.bonds.offset, b.bonds.offset) &&
         same_vector(a.bonds.neighbor, b.bonds.neighbor) && same_vector(a.bonds.bond, b.bonds.bond) &&
         same_vector(a.whole_degree, b.whole_degree) && a.bond_tolerance == b.bond_tolerance &&
         a.container_bounds.min == b.container_bounds.min && a.container_bounds.max == b.container_bounds.max &&
         a.container_volume == b.container_volume && a.figures == b.figures && a.container == b.container;
}

bool same_share(const Subdomain& a, const Subdomain& b) {
  return same_domain(a.domain, b.domain) && a.owned_begin == b.owned_begin && a.owned_end == b.owned_end &&
         same_vector(a.element, b.element) && same_vector(a.bond, b.bond) && a.whole_bonds == b.whole_bonds &&
         a.partition.block == b.partition.block && a.partition.start == b.partition.start && a.rank == b.rank;
}

// Rank 0 scatters the domain; every rank compares what it received with
// the share it cuts from its own copy, then makes it whole again.
void check_scattered(const Domain& d, const std::string& name) {
  const Communicator& all = Communicator::world();
  std::shared_ptr<DistributedDomain> held =
      DistributedDomain::scatter(all.rank() == 0 ? std::make_unique<Domain>(d) : nullptr, d.container, all);
  const Subdomain cut = extract_subdomain(d, all.partition(d.count()), all.rank());
  check(held->count() == d.count() && held->bond_count() == d.bond_count(), name + ": scattered counts");
  check(all.distributed() == held->distributed(), name + ": distributed on several ranks only");
  check(all.rank() == 0 || !all.distributed() ? held->whole() && same_domain(*held->whole(), d) : !held->whole(),
        name + ": the whole domain is held by rank 0 alone");
  if (all.distributed())
    check(held->share() && same_share(*held->share(), cut), name + ": the share received is the share cut here");
  // A second material on a set that crosses every share.
  Material copper;
  copper.name = "copper";
  copper.resistivity = 1.7e-8;
  std::vector<index_t> set;
  for (std::size_t i = 0; i < d.count(); i += 7) set.push_back(static_cast<index_t>(i));
  held->set_material(set, copper, "test");
  Domain expected = d;
  expected.materials.push_back(copper);
  for (index_t i : set) expected.material[i] = static_cast<std::int32_t>(expected.materials.size() - 1);
  if (held->share())
    check(same_share(*held->share(), extract_subdomain(expected, all.partition(d.count()), all.rank())),
          name + ": a material set after the scatter reaches the share");
  held->make_whole();
  check(!held->distributed() && held->whole() && same_domain(*held->whole(), expected),
        name + ": made whole, every rank holds the domain rank 0 sent");
  std::string message;
  try {
    held->set_material({static_cast<index_t>(d.count())}, copper, "d:set_material");
  } catch (const InputError& e) {
    message = e.what();
  }
  check(message.find("is not in this domain") != std::string::npos, name + ": an element beyond the domain is refused");
}

void check_domain(const Domain& d, const std::string& name) {
  check_scattered(d, name);
  check_share_halo(d, name);
  check_share_thermal(d, name);
  check_share_electric(d, name, false);
  check_share_electric(d, name, true);
  check_share_components(d, name);
  check_share_cg(d, name);
  const Communicator& all = Communicator::world();
  const TableSurfaces surfaces(terreros_table());
  const ElectricalNetwork net = build_network(d, surfaces);
  ElectricalConditions bc;
  bc.potentials.push_back({"top", face_elements(d, Face::zmin, 3.0).elements, 1.0});
  bc.potentials.push_back({"bottom", face_elements(d, Face::zmax, 3.0).elements, 0.0});
  ElectricSettings alone, together;
  alone.solver.name = together.solver.name = "cg";
  alone.solver.tolerance = together.solver.tolerance = 1e-10;
  together.solver.communicator = &all;
  const ElectricSolution a = solve_electric(d, net, bc, alone);
  const ElectricSolution t = solve_electric(d, net, bc, together);
  compare(t.potential, a.potential, name + ": potentials");
  compare(t.current, a.current, name + ": bond currents");
  compare(t.electrode_current, a.electrode_current, name + ": electrode currents");
  compare({t.resistance}, {a.resistance}, name + ": resistance");
  check(t.report.iterations == a.report.iterations, name + ": the same CG iterations");
  check(same_bits({t.report.residual, t.report.residual_floor}, {a.report.residual, a.report.residual_floor}),
        name + ": b - K x and its round-off floor, summed over the ranks: the one-rank figures, bit for bit");
  // Multigrid across the ranks: its hierarchy follows the ranks, so the
  // answer agrees to the tolerance, not to the bit. Both solved to 1e-12;
  // the potentials (of order 1 V) agree to 1e-9.
  ElectricSettings amg = together, tight = alone;
  amg.solver.name = "amg-cg";
  amg.solver.tolerance = tight.solver.tolerance = 1e-12;
  const ElectricSolution m = solve_electric(d, net, bc, amg);
  const ElectricSolution c = solve_electric(d, net, bc, tight);
  check(relative_difference(m.potential, c.potential) <= 1e-9,
        name + ": amg-cg on all ranks agrees with cg on one (" + std::to_string(relative_difference(m.potential, c.potential)) + ")");
  check(m.report.iterations < c.report.iterations / 3, name + ": amg-cg needs far fewer iterations");
  // SSOR across the ranks: each rank sweeps its own rows and t's ghosts are
  // exchanged; the blocks follow the ranks, so again to the tolerance. On
  // one rank (any thread count) it is the same bits as ssor-cg alone.
  ElectricSettings ssor = amg, ssor_alone = tight;
  ssor.solver.name = ssor_alone.solver.name = "ssor-cg";
  const ElectricSolution s = solve_electric(d, net, bc, ssor);
  const ElectricSolution s1 = solve_electric(d, net, bc, ssor_alone);
  check(s.report.converged && s.report.residual <= 1e-12, name + ": ssor-cg on all ranks converges to 1e-12");
  check(relative_difference(s.potential, c.potential) <= 1e-9,
        name + ": ssor-cg on all ranks agrees with cg on one (" + std::to_string(relative_difference(s.potential, c.potential)) + ")");
  check(relative_difference(s1.potential, c.potential) <= 1e-9, name + ": ssor-cg on one rank agrees with cg");
  check(s.report.iterations < 0.6 * c.report.iterations, name + ": ssor-cg on all ranks needs under 0.6 of cg's iterations (" +
                                                           std::to_string(s.report.iterations) + " against " +
                                                           std::to_string(c.report.iterations) + ")");
  // Deflation across the ranks: every rank numbers the same aggregates as
  // one rank and solves the same coarse system, its E and Z^T v summed over
  // the ranks; the blocks follow the ranks as for ssor-cg, so to the
  // tolerance. Every rank must hold the same E, or the ranks' coarse
  // solutions would differ and the CG lose its way: the iterations stay
  // within a few of one rank's, and fewer than ssor-cg's on the same ranks.
  ElectricSettings deflated = ssor, deflated_alone = ssor_alone;
  deflated.solver.name = deflated_alone.solver.name = "deflated-ssor-cg";
  deflated.solver.aggregate_rows = deflated_alone.solver.aggregate_rows = 64;
  const ElectricSolution f = solve_electric(d, net, bc, deflated);
  const ElectricSolution f1 = solve_electric(d, net, bc, deflated_alone);
  check(f.report.converged && f.report.residual <= 1e-12, name + ": deflated-ssor-cg on all ranks converges to 1e-12");
  check(f.report.aggregates == f1.report.aggregates && f.report.aggregates > 1,
        name + ": deflated-ssor-cg on all ranks has one rank's aggregates (" + std::to_string(f.report.aggregates) + ")");
  check(relative_difference(f.potential, c.potential) <= 1e-9,
        name + ": deflated-ssor-cg on all ranks agrees with cg on one (" +
            std::to_string(relative_difference(f.potential, c.potential)) + ")");
  check(relative_difference(f.current, c.current) <= 1e-7 && std::abs(f.resistance / c.resistance - 1) <= 1e-9,
        name + ": and so do its currents and R");
  const double saved = static_cast<double>(f.report.iterations) / s.report.iterations,
               saved_alone = static_cast<double>(f1.report.iterations) / s1.report.iterations;
  check(saved <= 1.25 * saved_alone,
        name + ": deflated-ssor-cg on all ranks takes " + std::to_string(f.report.iterations) + " iterations against ssor-cg's " +
            std::to_string(s.report.iterations) + " (one rank: " + std::to_string(f1.report.iterations) + " against " +
            std::to_string(s1.report.iterations) + ")");

  // Heat: Joule sources, one face held, an implicit step and the steady state.
  ThermalConditions tc;
  tc.fixed.push_back({"cold", face_elements(d, Face::zmax, 3.0).elements, 293.15});
  const HeatConduction heat(d, build_thermal_network(d, surfaces), tc);
  std::vector<double> Q(d.count());
  // Sources on the connected elements only (a rattler has no steady state).
  for (std::size_t i = 0; i < d.count(); ++i)
    Q[i] = std::isfinite(a.potential[i]) ? 1e-3 * (1.0 + std::sin(1e3 * d.z[i])) : 0.0;
  SolverSettings self_solver, all_solver;
  self_solver.name = all_solver.name = "cg";
  self_solver.tolerance = all_solver.tolerance = 1e-12;
  all_solver.communicator = &all;
  std::vector<double> T_alone(d.count(), 293.15), T_together(d.count(), 293.15);
  const double dt = 50 * heat.explicit_step_limit();
  for (int step = 0; step < 3; ++step) {
    heat.step_implicit(T_alone, heat.sources(Q), dt, self_solver);
    heat.step_implicit(T_together, heat.sources(Q), dt, all_solver);
  }
  compare(T_together, T_alone, name + ": three implicit heat steps");
  // Explicit steps that exchange only the ghosts' temperatures, the whole
  // field gathered once at the end.
  std::vector<double> E_alone(d.count(), 293.15), E_together(d.count(), 293.15);
  const double h = heat.explicit_step_limit();
  for (int step = 0; step < 20; ++step) {
    heat.step_explicit(E_alone, heat.sources(Q), h);
    heat.step_explicit(E_together, heat.sources(Q), h, all, false);
  }
  heat.gather_temperatures(E_together, all);
  compare(E_together, E_alone, name + ": twenty explicit steps exchanging only the halo");
  heat.steady(T_alone, heat.sources(Q), self_solver);
  heat.steady(T_together, heat.sources(Q), all_solver);
  compare(T_together, T_alone, name + ": steady temperatures");

  // One rank holding other conductances: refused on every rank.
  if (all.distributed()) {
    ElectricalNetwork other = net;
    if (all.rank() == all.size() - 1) other.conductance[0] *= 1.0 + 1e-12;
    std::string message;
    try {
      solve_electric(d, other, bc, together);
    } catch (const InputError& e) {
      message = e.what();
    }
    check(message.find("the ranks disagree on the network") != std::string::npos,
          name + ": a rank with other conductances is refused (got \"" + message + "\")");
  }
  if (all.rank() == 0)
    std::printf("%s: %zu elements, %d ranks: R = %.12e ohm, %d CG iterations; ssor-cg %d (one rank %d), "
                "deflated-ssor-cg %d on %zu aggregates (one rank %d)\n",
                name.c_str(), d.count(), all.size(), t.resistance, t.report.iterations, s.report.iterations,
                s1.report.iterations, f.report.iterations, f.report.aggregates, f1.report.iterations);
}
}  // namespace

// Several largest values in one reduction: each entry's over the ranks,
// whichever rank holds it (rank r offers r, -r and a value only rank 0
// makes large).
void check_largest_values() {
  const Communicator& all = Communicator::world();
  std::vector<double> values = {static_cast<double>(rank), -static_cast<double>(rank), rank == 0 ? 1e300 : -1e300};
  all.largest(values);
  check(values == std::vector<double>{static_cast<double>(all.size() - 1), 0.0, 1e300},
        "largest over the ranks, entry by entry, in one reduction");
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  try {
    check_domain(test::notched_two_materials(1.3e-4), "notched FCC lattice, two materials");
    check_domain(small_packing(), "packed cylinder");
    check_empty_share();
    check_largest_values();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: error: %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  int total = 0;
  MPI_Allreduce(&failures, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (rank == 0) {
    if (total == 0) std::printf("mpi ranks=%d: all checks passed\n", size);
    else std::printf("mpi ranks=%d: %d check(s) failed\n", size, total);
  }
  MPI_Finalize();
  return total == 0 ? 0 : 1;
}

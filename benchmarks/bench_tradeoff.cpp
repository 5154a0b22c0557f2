// The speed-accuracy trade (issue 8, "Choosing speed or accuracy" in
// benchmarks/README.md): error against the analytic answer, wall time and
// memory, for the choices a user makes.
//
// Run:    OMP_NUM_THREADS=2 ./build/benchmarks/bench_tradeoff count [max_count=20000] [seeds=3] [min_count]
//           (min_count: rows below it are kept from the CSV already there)
//         OMP_NUM_THREADS=2 ./build/benchmarks/bench_tradeoff lattice [max_elements=1.1e6]
//         OMP_NUM_THREADS=2 ./build/benchmarks/bench_tradeoff tolerance [count=20000]
//         OMP_NUM_THREADS=2 ./build/benchmarks/bench_tradeoff thermal [count=5000]
// Prints and writes (benchmarks/results/tradeoff_<study>.csv):
//   count      (a, c, e) the uniform cylinder r = 1 mm, l = 5 mm, 1 V, packed
//              at 1000 .. max_count elements x seeds: the error of R against
//              rho_e l / A for the surface models "table" and "voronoi", with
//              three electrode definitions: element centres held, selected
//              within 0.05 r or 0.5 r of each end face, and face electrodes
//              (electric/face_electrode.h); also the error against
//              rho_e l_c / A where l_c is the distance between the electrodes'
//              mean centre planes (what held centres actually span); seconds for the packing, the
//              surfaces (the tessellation for voronoi), the network and the
//              solve; resident memory the row added.
//   lattice    (a) the same cylinder as FCC lattices of ~2 10^4, ~1.7 10^5
//              and ~1.3 10^6 elements (a packing of 10^6 takes hours on two
//              cores).
//   tolerance  (b) one packing: the CG tolerance from 1e-3 to 1e-12: error of
//              R against the analytic answer and against the 1e-13 solution,
//              iterations, solve seconds.
//   thermal    (d) a packed cylinder, ends held at 293.15 K, 0.05 V, heated
//              for 1 s (0.15 of the diffusion time l^2 rho c / lambda): the
//              centre temperature rise against the analytic series solution
//              of the 1-D problem and against a run at a tenth of the
//              explicit limit, for explicit steps at 1 and 0.5 of the limit
//              and implicit steps of 1, 10, 100, 1000 limits; seconds.
#include <malloc.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "results_csv.h"
#include "electric/electric_solve.h"
#include "electric/face_electrode.h"
#include "electric/voronoi_surfaces.h"
#include "geometry/cylinder.h"
#include "packing/compaction.h"
#include "packing/lattice.h"
#include "scene/time_loop.h"

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

constexpr double radius = 1e-3, length = 5e-3, rho_e = 0.73e-6, density = 7900, heat = 500, lambda = 15;
const double area = std::numbers::pi * radius * radius;
const double r_th = rho_e * length / area;

ohm::Material steel() { return {"AISI 304L", density, 210e9, 0.3, rho_e, heat, lambda}; }
ohm::ShapePtr cylinder() { return std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, radius, length); }

ohm::Domain packed(std::size_t count, std::uint64_t seed) {
  ohm::PackParameters p;
  p.shape = cylinder();
  p.count = count;
  p.seed = seed;
  p.material = steel();
  p.progress = false;
  return ohm::pack(p).domain;
}

// Resident memory now, bytes (after handing freed memory back).
double resident_bytes() {
  malloc_trim(0);
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096.0;
}

struct Electrodes {
  ohm::ElectricalConditions bc;
  double span;  // distance between the mean centre planes of the two electrodes, m
};
// Electrodes on the end faces: the elements within `tolerance` x r of each
// face, held at their centres, or (tolerance < 0) face electrodes.
Electrodes end_faces(const ohm::Domain& d, const ohm::SurfaceModel& surfaces, double tolerance) {
  Electrodes e;
  const auto top = ohm::face_elements(d, ohm::Face::zmin, std::max(tolerance, 0.05)).elements;
  const auto bottom = ohm::face_elements(d, ohm::Face::zmax, std::max(tolerance, 0.05)).elements;
  double zt = 0, zb = 0;
  for (auto i : top) zt += d.z[i] / static_cast<double>(top.size());
  for (auto i : bottom) zb += d.z[i] / static_cast<double>(bottom.size());
  if (tolerance < 0) {
    e.bc.potentials.push_back(ohm::face_electrode(d, surfaces, top, ohm::Face::zmin, 1.0, "top"));
    e.bc.potentials.push_back(ohm::face_electrode(d, surfaces, bottom, ohm::Face::zmax, 0.0, "bottom"));
    e.span = length;
  } else {
    e.bc.potentials.push_back(ohm::PotentialCondition{"top", top, 1.0, {}});
    e.bc.potentials.push_back(ohm::PotentialCondition{"bottom", bottom, 0.0, {}});
    e.span = zb - zt;
  }
  return e;
}

const char* electrode_name(double tolerance) {
  return tolerance < 0 ? "faces" : tolerance < 0.1 ? "centres" : "centres-0.5r";
}

struct Outcome {
  double resistance, surfaces_s, network_s, solve_s, memory;
  int iterations;
  std::size_t bonds;
  double span;
};

// One model on one domain: surfaces, network, solve, timed apart.
Outcome evaluate(const ohm::Domain& d, const std::string& model, double tolerance, double electrode_tolerance) {
  Outcome o{};
  const double before = resident_bytes();
  auto t0 = Clock::now();
  std::shared_ptr<const ohm::SurfaceModel> surfaces;
  std::shared_ptr<ohm::Domain> faces;
  const ohm::Domain* net_domain = &d;
  if (model == "voronoi") {
    const ohm::LaguerreCells cells = ohm::laguerre_cells(d);
    faces = std::make_shared<ohm::Domain>(ohm::face_bonded(d, cells));
    surfaces = std::make_shared<ohm::VoronoiSurfaces>(*faces, cells);
    net_domain = faces.get();
  } else {
    surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
  }
  o.surfaces_s = since(t0);
  t0 = Clock::now();
  const ohm::ElectricalNetwork net = ohm::build_network(*net_domain, *surfaces);
  o.network_s = since(t0);
  const Electrodes e = end_faces(*net_domain, *surfaces, electrode_tolerance);
  ohm::ElectricSettings settings;
  settings.solver.name = "cg";  // the figures in benchmarks/README.md
  settings.solver.tolerance = tolerance;
  t0 = Clock::now();
  const ohm::ElectricSolution r = ohm::solve_electric(*net_domain, net, e.bc, settings);
  o.solve_s = since(t0);
  o.memory = resident_bytes() - before;
  o.resistance = r.resistance;
  o.iterations = r.report.iterations;
  o.bonds = net_domain->bond_count();
  o.span = e.span;
  return o;
}

double mean_radius(const ohm::Domain& d) {
  double s = 0;
  for (double r : d.radius) s += r / static_cast<double>(d.count());
  return s;
}

// tradeoff_<study>.csv; min_count > 0 keeps the rows of an earlier run below it.
std::ofstream open_csv(const std::string& study, const char* header, double min_count = 0) {
  return results_csv("tradeoff_" + study + ".csv", header, min_count);
}

// (a, c, e) element count x surface model x electrode layer.
void count_study(double max_count, int seeds, double min_count) {
  auto csv = open_csv("count",
                      "elements,seed,mean_radius_um,surfaces,electrodes,bonds,resistance,error_percent,"
                      "span_mm,error_span_percent,iterations,pack_seconds,surfaces_seconds,network_seconds,"
                      "solve_seconds,memory_mb",
                      min_count);
  std::printf("(a, c, e) uniform cylinder, 1 V, OMP_NUM_THREADS=%d; error of R against rho_e l / A = %.6e ohm, "
              "and against rho_e l_c / A (l_c: between the electrodes' mean centre planes)\n",
              omp_get_max_threads(), r_th);
  std::printf("%8s %4s %6s %8s %12s | %8s %8s | %6s %8s %8s %8s %8s\n", "elements", "seed", "r um", "surfaces",
              "electrodes",
              "err %", "err l_c %", "iter", "pack s", "surf s", "solve s", "mem MB");
  for (double n : {1000.0, 2000.0, 5000.0, 10000.0, 20000.0, 40000.0, 80000.0}) {
    if (n > max_count) break;
    if (n < min_count) continue;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto t0 = Clock::now();
      const ohm::Domain d = packed(static_cast<std::size_t>(n), static_cast<std::uint64_t>(seed));
      const double pack_s = since(t0);
      for (const char* model : {"table", "voronoi"})
        for (double electrode : {0.05, 0.5, -1.0}) {
          const Outcome o = evaluate(d, model, 1e-10, electrode);
          const double error = 100 * (o.resistance / r_th - 1);
          const double error_span = 100 * (o.resistance / (rho_e * o.span / area) - 1);
          std::printf("%8zu %4d %6.1f %8s %12s | %+8.2f %+8.2f | %6d %8.2f %8.3f %8.4f %8.1f\n", d.count(), seed,
                      1e6 * mean_radius(d), model, electrode_name(electrode), error, error_span, o.iterations, pack_s, o.surfaces_s,
                      o.solve_s, o.memory / 1e6);
          std::fflush(stdout);
          csv << d.count() << "," << seed << "," << 1e6 * mean_radius(d) << "," << model << ","
              << electrode_name(electrode) << ","
              << o.bonds << "," << o.resistance << "," << error << "," << 1e3 * o.span << "," << error_span << ","
              << o.iterations << "," << pack_s << "," << o.surfaces_s << "," << o.network_s << "," << o.solve_s
              << "," << o.memory / 1e6 << "\n";
        }
    }
  }
}

// (a) large counts on FCC lattices.
void lattice_study(double max_elements) {
  auto csv = open_csv("lattice",
                      "elements,spacing_um,surfaces,electrodes,bonds,resistance,error_percent,span_mm,error_span_percent,"
                      "iterations,lattice_seconds,surfaces_seconds,network_seconds,solve_seconds,memory_mb");
  std::printf("(a) uniform cylinder as FCC lattices, 1 V, OMP_NUM_THREADS=%d\n", omp_get_max_threads());
  std::printf("%9s %8s %8s %8s | %8s %9s | %6s %8s %8s %8s %8s\n", "elements", "s um", "surfaces", "electr.",
              "err %", "err l_c %",
              "iter", "build s", "surf s", "solve s", "mem MB");
  // FCC layers lie spacing / sqrt 2 apart from z = r: spacings for which k
  // layers reach the far end face exactly, r + k s / sqrt 2 = l - r.
  for (int layers : {70, 140, 240}) {
    const double spacing = length / (layers / std::numbers::sqrt2 + 1.0);
    ohm::LatticeParameters p;
    p.shape = cylinder();
    p.spacing = spacing;
    p.arrangement = ohm::Arrangement::fcc;
    p.material = steel();
    const auto t0 = Clock::now();
    const ohm::Domain d = ohm::make_lattice(p);
    const double build_s = since(t0);
    if (static_cast<double>(d.count()) > max_elements) break;
    for (const char* model : {"table", "voronoi"})
      for (double electrode : {0.05, -1.0}) {
      const Outcome o = evaluate(d, model, 1e-10, electrode);
      const double error = 100 * (o.resistance / r_th - 1);
      const double error_span = 100 * (o.resistance / (rho_e * o.span / area) - 1);
      std::printf("%9zu %8.1f %8s %8s | %+8.2f %+9.2f | %6d %8.2f %8.3f %8.3f %8.1f\n", d.count(), 1e6 * spacing, model,
                  electrode_name(electrode), error, error_span, o.iterations, build_s, o.surfaces_s, o.solve_s,
                  o.memory / 1e6);
      std::fflush(stdout);
      csv << d.count() << "," << 1e6 * spacing << "," << model << "," << electrode_name(electrode) << "," << o.bonds
          << "," << o.resistance << ","
          << error << "," << 1e3 * o.span << "," << error_span << "," << o.iterations << "," << build_s << ","
          << o.surfaces_s << "," << o.network_s << "," << o.solve_s << "," << o.memory / 1e6 << "\n";
    }
  }
}

// (b) CG tolerance.
void tolerance_study(double count) {
  auto csv = open_csv("tolerance", "elements,surfaces,tolerance,resistance,error_percent,deviation,iterations,"
                                   "solve_seconds");
  const ohm::Domain d = packed(static_cast<std::size_t>(count), 1);
  std::printf("(b) CG tolerance, uniform cylinder, %zu packed elements, OMP_NUM_THREADS=%d; deviation: |R - R(1e-13)| / R(1e-13)\n",
              d.count(), omp_get_max_threads());
  std::printf("%8s %9s | %9s %10s | %6s %8s\n", "surfaces", "tolerance", "err %", "deviation", "iter", "solve s");
  for (const char* model : {"table", "voronoi"}) {
    const double reference = evaluate(d, model, 1e-13, 0.05).resistance;
    for (double tolerance : {1e-3, 1e-4, 1e-5, 1e-6, 1e-8, 1e-10, 1e-12}) {
      // Best of three solves: the time of one is a few milliseconds.
      Outcome o = evaluate(d, model, tolerance, 0.05);
      for (int k = 0; k < 2; ++k) o.solve_s = std::min(o.solve_s, evaluate(d, model, tolerance, 0.05).solve_s);
      const double error = 100 * (o.resistance / r_th - 1);
      const double deviation = std::abs(o.resistance - reference) / reference;
      std::printf("%8s %9.0e | %+9.3f %10.2e | %6d %8.4f\n", model, tolerance, error, deviation, o.iterations,
                  o.solve_s);
      csv << d.count() << "," << model << "," << tolerance << "," << o.resistance << "," << error << "," << deviation
          << "," << o.iterations << "," << o.solve_s << "\n";
    }
  }
}

// theta(l/2, t) - theta_0 for u_t = a u_zz + q, u(0) = u(l) = 0, u(z, 0) = 0:
// sum over odd n of 4 q / (n pi k_n^2 a) (1 - exp(-a k_n^2 t)) sin(n pi / 2), k_n = n pi / l.
double centre_rise(double q, double a, double t) {
  double u = 0;
  for (int n = 1; n < 20001; n += 2) {
    const double k = n * std::numbers::pi / length;
    u += 4 * q / (n * std::numbers::pi * k * k * a) * (1 - std::exp(-a * k * k * t)) * std::sin(n * std::numbers::pi / 2);
  }
  return u;
}

// (d) thermal step and scheme.
void thermal_study(double count) {
  auto csv = open_csv("thermal", "elements,stepping,dt_over_limit,steps,centre_rise,error_percent,"
                                 "deviation_percent,run_seconds");
  const auto d = std::make_shared<ohm::Domain>(packed(static_cast<std::size_t>(count), 1));
  const double volts = 0.05, duration = 1.0;
  const double q = (volts / length) * (volts / length) / (rho_e * density * heat);  // K/s
  const double a = lambda / (density * heat);
  const double analytic = centre_rise(q, a, duration);
  // The centre: elements within one mean radius of the mid-plane and of the axis.
  std::vector<std::size_t> centre;
  const double r = mean_radius(*d);
  for (std::size_t i = 0; i < d->count(); ++i)
    if (std::abs(d->z[i] - length / 2) < 1.5 * r && std::hypot(d->x[i], d->y[i]) < 1.5 * r) centre.push_back(i);
  auto run = [&](ohm::Stepping stepping, double factor, double limit, double& seconds, std::size_t& steps) {
    ohm::Scene s;
    s.domain = d;
    s.electric.emplace();
    s.electric->settings.solver.tolerance = 1e-12;
    s.electric->surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
    const auto top = ohm::face_elements(*d, ohm::Face::zmin).elements;
    const auto bottom = ohm::face_elements(*d, ohm::Face::zmax).elements;
    s.electric->conditions.potentials = {{"top", top, volts}, {"bottom", bottom, 0.0}};
    s.thermal.emplace();
    s.thermal->surfaces = s.electric->surfaces;
    s.thermal->settings.stepping = stepping;
    s.thermal->settings.solver.tolerance = 1e-12;
    s.thermal->conditions.fixed = {{"top", top, 293.15}, {"bottom", bottom, 293.15}};
    ohm::RunSettings rs;
    rs.duration = duration;
    rs.dt = factor * limit;
    rs.progress = false;
    const ohm::RunReport report = ohm::run(s, rs);
    seconds = report.seconds;
    steps = report.thermal_steps;
    double rise = 0;
    for (std::size_t i : centre) rise += (s.temperature()[i] - 293.15) / static_cast<double>(centre.size());
    return rise;
  };
  double seconds = 0;
  std::size_t steps = 0;
  // The explicit limit of this network.
  double limit = 0;
  {
    ohm::Scene s;
    s.domain = d;
    s.thermal.emplace();
    s.thermal->surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
    limit = s.heat_conduction().explicit_step_limit();
  }
  const double fine = run(ohm::Stepping::explicit_euler, 0.1, limit, seconds, steps);
  std::printf("(d) ends held at 293.15 K, %.2f V, %.1f s (%.2f diffusion times), %zu packed elements, %zu centre "
              "elements, OMP_NUM_THREADS=%d; explicit limit %.3e s\n",
              volts, duration, duration * a / (length * length), d->count(), centre.size(), omp_get_max_threads(),
              limit);
  std::printf("centre rise: analytic (1-D series) %.5f K; DEM at 0.1 limit (reference) %.5f K (%+.2f %%)\n", analytic,
              fine, 100 * (fine / analytic - 1));
  std::printf("%9s %8s %8s | %10s %8s %12s | %8s\n", "stepping", "dt/limit", "steps", "rise K", "err %",
              "vs 0.1 lim %", "run s");
  csv << d->count() << ",explicit,0.1," << steps << "," << fine << "," << 100 * (fine / analytic - 1) << ",0,"
      << seconds << "\n";
  const std::pair<ohm::Stepping, double> ways[] = {
      {ohm::Stepping::explicit_euler, 1.0},    {ohm::Stepping::explicit_euler, 0.5},
      {ohm::Stepping::implicit_euler, 1.0},    {ohm::Stepping::implicit_euler, 10.0},
      {ohm::Stepping::implicit_euler, 100.0},  {ohm::Stepping::implicit_euler, 1000.0}};
  for (const auto& [stepping, factor] : ways) {
    const double rise = run(stepping, factor, limit, seconds, steps);
    const char* name = ohm::stepping_name(stepping);
    std::printf("%9s %8.1f %8zu | %10.5f %+8.3f %+12.4f | %8.3f\n", name, factor, steps, rise,
                100 * (rise / analytic - 1), 100 * (rise / fine - 1), seconds);
    std::fflush(stdout);
    csv << d->count() << "," << name << "," << factor << "," << steps << "," << rise << ","
        << 100 * (rise / analytic - 1) << "," << 100 * (rise / fine - 1) << "," << seconds << "\n";
  }
}
}  // namespace

int main(int argc, char** argv) {
  const std::string study = argc > 1 ? argv[1] : "count";
  if (study == "count")
    count_study(argc > 2 ? std::atof(argv[2]) : 20000, argc > 3 ? std::atoi(argv[3]) : 3,
                argc > 4 ? std::atof(argv[4]) : 0);
  else if (study == "lattice")
    lattice_study(argc > 2 ? std::atof(argv[2]) : 1.1e6);
  else if (study == "tolerance")
    tolerance_study(argc > 2 ? std::atof(argv[2]) : 20000);
  else if (study == "thermal")
    thermal_study(argc > 2 ? std::atof(argv[2]) : 5000);
  else {
    std::fprintf(stderr, "usage: bench_tradeoff count [max_count] [seeds] [min_count] | lattice [max_elements] | "
                         "tolerance [count] | thermal [count]\n");
    return 2;
  }
}

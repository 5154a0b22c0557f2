// The notched specimen against FEM (issue 6, validation c; the paper's
// section 3.2 and Figures 6 to 8).
// Usage:  OMP_NUM_THREADS=2 ./build/benchmarks/bench_notched [max_elements=40000] [seeds=1] [models]
//         (models: each packing also with Laguerre surfaces, with centre and
//         with face electrodes, written to benchmarks/results/notched_models.csv)
// Prints: for ohm.pack domains of the notched cylinder (r = 1 mm, l = 5 mm
//         less a torus of major radius 1 mm and minor radius 0.5 mm at
//         mid-length) of 5000, 10000, 20000, 40000 elements, 1 V between the
//         end faces, adiabatic, 293.15 K, 0.5 ms: the number of elements in
//         the weakest section (slice 4 mean radii thick at mid-length), the
//         errors on R, on the centre temperature rise (the mean over the
//         elements within two mean radii of the axis point in the notch
//         plane: single elements scatter, see the README) and on the
//         maximum rise, against the finest FEM row of
//         benchmarks/fem/notched_fem.csv, beside the paper's Figure 6; and
//         the potential gradient in the notch (over the middle fifth of the
//         axis) against FEM.
//         CSV: benchmarks/results/notched.csv (Figure 6) and
//         benchmarks/results/notched_profiles.csv (Figures 7 and 8: the
//         potential and temperature along the axis, 10000 elements, binned).
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "electric/face_electrode.h"
#include "electric/voronoi_surfaces.h"
#include "geometry/csg.h"
#include "geometry/cylinder.h"
#include "geometry/torus.h"
#include "packing/compaction.h"
#include "scene/time_loop.h"
#include "results_csv.h"

namespace {
constexpr double radius = 1e-3, length = 5e-3, notch = 0.5e-3;

// Columns of a CSV file by name.
std::vector<std::map<std::string, double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ohm::FileError("cannot read " + path + " (run benchmarks/fem/notched_fem.py)");
  std::vector<std::string> header;
  std::vector<std::map<std::string, double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> fields;
    std::istringstream s(line);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::map<std::string, double> row;
    for (std::size_t k = 0; k < header.size() && k < fields.size(); ++k) row[header[k]] = std::atof(fields[k].c_str());
    rows.push_back(row);
  }
  return rows;
}

// FEM value along the axis, linear between its samples.
double fem_at(const std::vector<std::map<std::string, double>>& p, double z, const char* key) {
  for (std::size_t k = 0; k + 1 < p.size(); ++k)
    if (z <= p[k + 1].at("z_m")) {
      const double a = p[k].at("z_m"), b = p[k + 1].at("z_m");
      return p[k].at(key) + (p[k + 1].at(key) - p[k].at(key)) * (z - a) / (b - a);
    }
  return p.back().at(key);
}
}  // namespace

int main(int argc, char** argv) {
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 40000;
  const int seeds = argc > 2 ? std::atoi(argv[2]) : 1;
  // models: also Laguerre surfaces, with centre and with face electrodes.
  struct Variant {
    bool voronoi, face;
  };
  std::vector<Variant> variants = {{false, false}};
  if (argc > 3 && std::string(argv[3]) == "models") variants = {{false, false}, {true, false}, {true, true}};
  const auto fem_rows = read_csv("benchmarks/fem/notched_fem.csv");
  const auto fem = fem_rows.back();
  const auto profile = read_csv("benchmarks/fem/notched_fem_profiles.csv");
  // The potential drop per unit length over the middle fifth of the axis.
  const double z0 = 0.4 * length, z1 = 0.6 * length;
  const double fem_gradient = (fem_at(profile, z0, "potential_V") - fem_at(profile, z1, "potential_V")) / (z1 - z0);
  const double fem_centre = fem.at("centre_K") - 293.15, fem_max = fem.at("max_K") - 293.15;
  std::printf("Notched specimen, 1 V, 0.5 ms adiabatic, OMP_NUM_THREADS=%d. FEM (h = %.4g mm, %g steps): R = %.6e ohm, "
              "centre rise %.3f K, maximum rise %.3f K, gradient in the notch %.2f V/m\n",
              omp_get_max_threads(), 1e3 * fem.at("h_m"), fem.at("steps"), fem.at("resistance_ohm"), fem_centre, fem_max,
              fem_gradient);
  std::printf("paper (Figure 6): R error 9.2 %% -> 6.7 %%, maximum temperature 11.6 %% -> 7.6 %% from 5000 to 40000 "
              "elements (100 -> 362 in the weakest section); gradient in the notch +14.5 %%\n");
  std::printf("%8s %4s %7s %7s %8s %8s | %8s %8s %8s %9s | %7s %7s\n", "elements", "seed", "r um", "section",
              "surfaces", "electr.", "R %", "centre %",
              "max %", "grad %", "pack s", "run s");
  std::filesystem::create_directories("benchmarks/results");
  const bool models = variants.size() > 1;  // their rows go to a CSV of their own (the plots read notched.csv)
  std::ofstream csv = results_csv(models ? "notched_models.csv" : "notched.csv",
                                  "elements,seed,mean_radius_um,weakest_section,resistance_ohm,"
                                  "resistance_error_percent,centre_rise_K,centre_error_percent,max_rise_K,"
                                  "max_error_percent,gradient_V_per_m,gradient_error_percent,pack_seconds,run_seconds,"
                                  "surfaces,electrodes");
  std::ofstream prof(models ? "/dev/null" : "benchmarks/results/notched_profiles.csv");
  prof << "z_m,elements_in_bin,potential_V,temperature_K,fem_potential_V,fem_temperature_K\n";
  for (double count : {5000.0, 10000.0, 20000.0, 40000.0}) {
    if (count > max_elements) break;
    for (int seed = 1; seed <= seeds; ++seed) {
      ohm::PackParameters p;
      p.shape = std::make_shared<ohm::Difference>(
          std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, radius, length),
          std::make_shared<ohm::Torus>(ohm::Vec3(0, 0, length / 2), 2, radius, notch));
      p.count = static_cast<std::size_t>(count);
      p.seed = static_cast<std::uint64_t>(seed);
      p.material = {"AISI 304L", 7900, 210e9, 0.3, 0.73e-6, 500, 15};
      p.progress = false;
      const ohm::PackResult packed = ohm::pack(p);
      const auto packed_domain = std::make_shared<ohm::Domain>(packed.domain);

      // One variant: surface model and electrode definition.
      for (const Variant& v : variants) {
      ohm::Scene s;
      s.electric.emplace();
      // cg: the solver of the figures in benchmarks/README.md (measured before ssor-cg became the default)
      s.electric->settings.solver.name = "cg";
      s.electric->settings.solver.tolerance = 1e-10;
      if (v.voronoi) {
        const ohm::LaguerreCells cells = ohm::laguerre_cells(*packed_domain);
        s.domain = std::make_shared<ohm::Domain>(ohm::face_bonded(*packed_domain, cells));
        s.electric->surfaces = std::make_shared<ohm::VoronoiSurfaces>(*s.domain, cells);
      } else {
        s.domain = packed_domain;
        s.electric->surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
      }
      const auto d = s.domain;
      const auto top = ohm::face_elements(*d, ohm::Face::zmin).elements;
      const auto bottom = ohm::face_elements(*d, ohm::Face::zmax).elements;
      if (v.face) {
        s.electric->conditions.potentials.push_back(ohm::face_electrode(*d, *s.electric->surfaces, top, ohm::Face::zmin, 1.0, "top"));
        s.electric->conditions.potentials.push_back(ohm::face_electrode(*d, *s.electric->surfaces, bottom, ohm::Face::zmax, 0.0, "bottom"));
      } else {
        s.electric->conditions.potentials.push_back(ohm::PotentialCondition{"top", top, 1.0, {}});
        s.electric->conditions.potentials.push_back(ohm::PotentialCondition{"bottom", bottom, 0.0, {}});
      }
      s.thermal.emplace();
      s.thermal->surfaces = s.electric->surfaces;
      ohm::RunSettings rs;
      rs.duration = 0.5e-3;
      rs.progress = false;
      const ohm::RunReport run = ohm::run(s, rs);
      const ohm::ElectricSolution& e = *s.electric->solution;
      const std::vector<double>& T = s.temperature();
      double mean_r = 0;
      for (double r : d->radius) mean_r += r / static_cast<double>(d->count());
      std::size_t section = 0, near = 0;
      double centre = 0, hottest = 0;
      // The potential gradient on the axis: a least-squares line through the
      // elements within 2 mean radii of the axis in the middle fifth.
      double sz = 0, su = 0, szz = 0, szu = 0, m = 0;
      for (std::size_t i = 0; i < d->count(); ++i) {
        const double x = d->x[i], y = d->y[i], z = d->z[i];
        if (std::abs(z - length / 2) < 2 * mean_r) ++section;
        if (std::sqrt(x * x + y * y + (z - length / 2) * (z - length / 2)) < 2 * mean_r) centre += T[i], ++near;
        hottest = std::max(hottest, T[i] - 293.15);
        if (x * x + y * y < 4 * mean_r * mean_r && z > z0 && z < z1 && std::isfinite(e.potential[i])) {
          sz += z, su += e.potential[i], szz += z * z, szu += z * e.potential[i], m += 1;
        }
      }
      centre = centre / static_cast<double>(near) - 293.15;
      const double gradient = -(m * szu - sz * su) / (m * szz - sz * sz);
      auto error = [](double ours, double ref) { return 100 * (ours / ref - 1); };
      std::printf("%8zu %4d %7.1f %7zu %8s %8s | %+8.2f %+8.2f %+8.2f %+9.2f | %7.1f %7.3f\n", d->count(), seed,
                  1e6 * mean_r, section, v.voronoi ? "voronoi" : "table", v.face ? "faces" : "centres", error(e.resistance, fem.at("resistance_ohm")), error(centre, fem_centre),
                  error(hottest, fem_max), error(gradient, fem_gradient), packed.seconds, run.seconds);
      std::fflush(stdout);
      csv << d->count() << "," << seed << "," << 1e6 * mean_r << "," << section << "," << e.resistance << ","
          << error(e.resistance, fem.at("resistance_ohm")) << "," << centre << "," << error(centre, fem_centre) << ","
          << hottest << "," << error(hottest, fem_max) << "," << gradient << "," << error(gradient, fem_gradient)
          << "," << packed.seconds << "," << run.seconds << "," << (v.voronoi ? "voronoi" : "table") << ","
          << (v.face ? "faces" : "centres") << "\n";
      if (count == 10000 && seed == 1 && &v == &variants[0]) {
        const int bins = 25;
        std::vector<double> u(bins, 0), t(bins, 0), n(bins, 0);
        for (std::size_t i = 0; i < d->count(); ++i) {
          if (d->x[i] * d->x[i] + d->y[i] * d->y[i] >= 4 * mean_r * mean_r || !std::isfinite(e.potential[i])) continue;
          const int j = std::min(bins - 1, static_cast<int>(d->z[i] / length * bins));
          u[j] += e.potential[i], t[j] += T[i], n[j] += 1;
        }
        for (int j = 0; j < bins; ++j) {
          if (n[j] == 0) continue;
          const double z = (j + 0.5) * length / bins;
          prof << z << "," << n[j] << "," << u[j] / n[j] << "," << t[j] / n[j] << ","
               << fem_at(profile, z, "potential_V") << "," << fem_at(profile, z, "temperature_K") << "\n";
        }
      }
      }  // variants
    }
  }
  std::printf(models ? "CSV: benchmarks/results/notched_models.csv\n"
                     : "CSV: benchmarks/results/notched.csv, benchmarks/results/notched_profiles.csv\n");
}

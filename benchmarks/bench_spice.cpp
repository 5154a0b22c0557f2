// ohmdem against ngspice on the same networks.
// Usage:  ./build/benchmarks/bench_spice [max_elements] [ngspice_limit_s]
// Prints: for packed cylinders (r = 1 mm, l = 5 mm, 1 V between the end
//         faces) of 500, 1000, 2000, 4000, ... elements, doubling until
//         max_elements (default 16000) or until ngspice took longer than
//         ngspice_limit_s (default 120 s): the wall time of ngspice -b on the
//         exported netlist (process start to exit: parse, reorder, factor,
//         write), the wall time of ohmdem's solve of the same netlist read
//         back (translation + CG to 1e-12, one thread) and of the scene's own
//         CG solve, their ratios, and the agreement of the two answers.
//         CSV: benchmarks/results/spice.csv.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "geometry/cylinder.h"
#include "io/ngspice_runner.h"
#include "io/spice_check.h"
#include "packing/compaction.h"
#include "results_csv.h"

int main(int argc, char** argv) {
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 16000;
  const double limit = argc > 2 ? std::atof(argv[2]) : 120;
  omp_set_num_threads(1);  // ngspice is single-threaded
  std::ofstream csv = results_csv("spice.csv",
                                  "elements,bonds,ngspice_seconds,ohmdem_netlist_seconds,ohmdem_scene_seconds,"
                                  "ratio_netlist,ratio_scene,potential_error,current_error");
  std::printf("ngspice (%s) against ohmdem (1 thread, CG to 1e-12) on packed cylinders, 1 V\n",
              ohm::find_ngspice().c_str());
  std::printf("%8s %8s %12s %14s %12s %9s %9s %10s %10s\n", "elements", "bonds", "ngspice s", "ohmdem net s",
              "ohmdem s", "ratio", "ratio", "u error", "i error");
  for (double count = 500; count <= max_elements; count *= 2) {
    ohm::PackParameters p;
    p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, 1e-3, 5e-3);
    p.count = static_cast<std::size_t>(count);
    p.material.resistivity = 0.73e-6;
    p.progress = false;
    omp_set_num_threads(2);  // packing is not what is timed
    ohm::Scene s;
    s.domain = std::make_shared<ohm::Domain>(ohm::pack(p).domain);
    omp_set_num_threads(1);
    s.electric.emplace();
    s.electric->settings.solver.tolerance = 1e-12;
    s.electric->surfaces = std::make_shared<ohm::TableSurfaces>(ohm::terreros_table());
    s.electric->conditions.potentials.push_back({"top", ohm::face_elements(*s.domain, ohm::Face::zmin).elements, 1.0});
    s.electric->conditions.potentials.push_back({"bottom", ohm::face_elements(*s.domain, ohm::Face::zmax).elements, 0.0});
    s.solve_electric();
    const double scene_seconds = s.electric->solution->report.seconds;
    // The netlist as ngspice reads it, solved by both programs.
    const ohm::Netlist n = ohm::scene_netlist(s).netlist;
    const ohm::SpiceCheck c = ohm::spice_check(n, {"cg", 1e-12, 0}, {});
    std::printf("%8zu %8zu %12.3f %14.4f %12.4f %9.0f %9.0f %10.1e %10.1e\n", s.domain->count(),
                s.domain->bond_count(), c.ngspice_seconds, c.ohmdem_seconds, scene_seconds,
                c.ngspice_seconds / c.ohmdem_seconds, c.ngspice_seconds / scene_seconds, c.potential_error,
                c.current_error);
    std::fflush(stdout);
    csv << s.domain->count() << "," << s.domain->bond_count() << "," << c.ngspice_seconds << "," << c.ohmdem_seconds
        << "," << scene_seconds << "," << c.ngspice_seconds / c.ohmdem_seconds << "," << c.ngspice_seconds / scene_seconds
        << "," << c.potential_error << "," << c.current_error << "\n";
    if (c.ngspice_seconds > limit) {
      std::printf("(stopped: ngspice took more than %.0f s)\n", limit);
      break;
    }
  }
  std::printf("ratio: ngspice wall time / ohmdem's (netlist read back; scene solve). CSV: benchmarks/results/spice.csv\n");
}

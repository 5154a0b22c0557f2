// Bond detection, renumbering and state-file cost against element count.
//
// Run:    ./build/bench_bonds [max_elements] [csv_path]
//         (defaults 1000000 and benchmarks/results/bonds.csv)
// Prints: for cubic lattices in a box of 10^3 .. max elements, the wall time
//         of bond detection with 1 and 2 OpenMP threads (same run, side by
//         side), their ratio, the Morton renumbering and the HDF5 save + load,
//         and writes the same rows as CSV. Times are the best of 3.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "core/domain.h"
#include "dem/bond_detection.h"
#include "geometry/box.h"
#include "io/state_file.h"
#include "packing/lattice.h"

namespace {
template <class F>
double best_of_3(F&& f) {
  double best = 1e300;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}
}  // namespace

int main(int argc, char** argv) {
  const double max_elements = argc > 1 ? std::atof(argv[1]) : 1e6;
  const std::string csv_path = argc > 2 ? argv[2] : "benchmarks/results/bonds.csv";
  std::filesystem::create_directories(std::filesystem::path(csv_path).parent_path());
  std::ofstream csv(csv_path);
  csv << "elements,bonds,detect_1thread_s,detect_2threads_s,speedup,renumber_s,save_load_s\n";
  std::printf("%10s %10s %12s %12s %8s %12s %12s\n", "elements", "bonds", "detect 1T s", "detect 2T s",
              "ratio", "renumber s", "save+load s");
  const std::string file = (std::filesystem::temp_directory_path() / "ohmdem_bench_bonds.h5").string();
  for (int side : {10, 22, 46, 100, 215}) {
    if (side * side * static_cast<double>(side) > max_elements * 1.0001) break;
    ohm::LatticeParameters p;
    p.spacing = 1e-4;
    p.shape = std::make_shared<ohm::Box>(ohm::Vec3::Zero(), ohm::Vec3::Constant(side * p.spacing));
    p.material.resistivity = 1e-6;
    ohm::Domain d = ohm::make_lattice(p);
    omp_set_num_threads(1);
    const double t1 = best_of_3([&] { ohm::detect_bonds(d); });
    omp_set_num_threads(2);
    const double t2 = best_of_3([&] { ohm::detect_bonds(d); });
    const double tr = best_of_3([&] { ohm::renumber_along_curve(d); });
    const double tio = best_of_3([&] {
      ohm::save_domain(d, file);
      (void)ohm::load_domain(file);
    });
    std::printf("%10zu %10zu %12.4f %12.4f %8.2f %12.4f %12.4f\n", d.count(), d.bond_count(), t1, t2, t1 / t2,
                tr, tio);
    csv << d.count() << "," << d.bond_count() << "," << t1 << "," << t2 << "," << t1 / t2 << "," << tr << ","
        << tio << "\n";
  }
  std::filesystem::remove(file);
  std::filesystem::remove(ohm::xdmf_path_for(file));
  std::printf("wrote %s\n", csv_path.c_str());
}

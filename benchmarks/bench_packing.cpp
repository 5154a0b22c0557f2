// ohm.pack on the paper's cylinder (r = 1 mm, l = 5 mm): cost and quality
// against element count.
//
// Run:    ./build/benchmarks/bench_packing [max_count] [csv_path]
//         (defaults 20000 and benchmarks/results/packing.csv)
// Prints: for 1000, 2000, 5000, 10000, 20000 (up to max_count) elements, the
//         wall time with 1 and 2 OpenMP threads in the same run and their
//         ratio, the compaction steps, and the quality figures of issue 3
//         (interior packing fraction, coordination, fabric ratio, overlaps,
//         protrusion). Both thread counts must give the same domain: checked.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>

#include "geometry/cylinder.h"
#include "packing/compaction.h"

int main(int argc, char** argv) {
  const double max_count = argc > 1 ? std::atof(argv[1]) : 20000;
  const std::string csv_path = argc > 2 ? argv[2] : "benchmarks/results/packing.csv";
  std::filesystem::create_directories(std::filesystem::path(csv_path).parent_path());
  std::ofstream csv(csv_path);
  csv << "elements,seconds_1thread,seconds_2threads,speedup,steps,mean_radius_um,packing_fraction,"
         "interior_packing_fraction,mean_coordination,fabric_ratio,mean_overlap,max_overlap,max_outside,same_domain\n";
  std::printf("%8s %9s %9s %6s %7s %8s %7s %8s %7s %7s %8s %8s %8s %5s\n", "elements", "1T s", "2T s", "ratio",
              "steps", "r_mean", "phi", "phi_int", "coord", "fabric", "ovl_mean", "ovl_max", "outside", "same");
  for (std::size_t count : {1000, 2000, 5000, 10000, 20000}) {
    if (static_cast<double>(count) > max_count) break;
    ohm::PackParameters p;
    p.shape = std::make_shared<ohm::Cylinder>(ohm::Vec3::Zero(), 2, 1e-3, 5e-3);
    p.count = count;
    p.material.resistivity = 0.73e-6;
    p.progress = false;
    omp_set_num_threads(1);
    const ohm::PackResult one = ohm::pack(p);
    omp_set_num_threads(2);
    const ohm::PackResult two = ohm::pack(p);
    const bool same = one.domain.x == two.domain.x && one.domain.radius == two.domain.radius;
    std::map<std::string, double> f(two.domain.figures.begin(), two.domain.figures.end());
    std::printf("%8zu %9.2f %9.2f %6.2f %7zu %8.1f %7.4f %8.4f %7.3f %7.3f %7.3f%% %7.3f%% %7.3f%% %5s\n", count,
                one.seconds, two.seconds, one.seconds / two.seconds, two.steps, 1e6 * f["mean_radius"],
                f["packing_fraction"], f["interior_packing_fraction"], f["mean_coordination"], f["fabric_ratio"],
                100 * f["mean_overlap"], 100 * f["max_overlap"], 100 * f["max_outside"], same ? "yes" : "NO");
    std::fflush(stdout);
    csv << count << "," << one.seconds << "," << two.seconds << "," << one.seconds / two.seconds << "," << two.steps
        << "," << 1e6 * f["mean_radius"] << "," << f["packing_fraction"] << "," << f["interior_packing_fraction"]
        << "," << f["mean_coordination"] << "," << f["fabric_ratio"] << "," << f["mean_overlap"] << ","
        << f["max_overlap"] << "," << f["max_outside"] << "," << (same ? 1 : 0) << "\n";
  }
  std::printf("wrote %s\n", csv_path.c_str());
}

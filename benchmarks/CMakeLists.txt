# Benchmarks: timing and scaling runs, never pass/fail tests. Build with the
# project; run by hand (see benchmarks/README.md).
add_executable(bench_bonds bench_bonds.cpp)
target_link_libraries(bench_bonds PRIVATE ohmdem_core)
add_executable(bench_packing bench_packing.cpp)
target_link_libraries(bench_packing PRIVATE ohmdem_core)
add_executable(bench_electric bench_electric.cpp)
target_link_libraries(bench_electric PRIVATE ohmdem_core)
add_executable(bench_spice bench_spice.cpp)
target_link_libraries(bench_spice PRIVATE ohmdem_core)
add_executable(bench_thermal bench_thermal.cpp)
target_link_libraries(bench_thermal PRIVATE ohmdem_core)
add_executable(bench_notched bench_notched.cpp)
target_link_libraries(bench_notched PRIVATE ohmdem_core)

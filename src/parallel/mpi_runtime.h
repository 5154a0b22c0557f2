#pragma once
// MPI for library code that needs it (hypre's multigrid) when it runs
// outside ohmdem's main(), as in the unit tests and benchmarks: initialised
// on first use as a single rank (Open MPI's singleton start, no mpirun
// needed), finalised at exit. Inside ohmdem, MpiSession has already done it.
namespace ohm {

void ensure_mpi();

}  // namespace ohm

#include "electric/amg_preconditioner.h"

#include <HYPRE.h>
#include <HYPRE_parcsr_ls.h>
#include <mpi.h>

#include <chrono>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.h"
#include "parallel/mpi_runtime.h"

namespace ohm {

namespace {
void check(HYPRE_Int code, const char* what) {
  if (code == 0) return;
  char description[256] = {0};
  HYPRE_DescribeError(code, description);
  HYPRE_ClearAllErrors();
  throw InputError(std::string("amg preconditioner: hypre ") + what + " failed: " + description);
}
}  // namespace

struct AmgPreconditioner::Hypre {
  HYPRE_IJMatrix matrix = nullptr;
  HYPRE_IJVector rhs = nullptr, solution = nullptr;
  HYPRE_ParCSRMatrix A = nullptr;
  HYPRE_ParVector b = nullptr, x = nullptr;
  HYPRE_Solver amg = nullptr;
  std::vector<HYPRE_BigInt> rows;  // 0 .. m-1
  mutable std::vector<double> buffer;
};

AmgPreconditioner::AmgPreconditioner(const NetworkLaplacian& K) : h_(std::make_unique<Hypre>()) {
  const auto start = std::chrono::steady_clock::now();
  ensure_mpi();
  static const bool hypre_ready = HYPRE_Init() == 0;
  (void)hypre_ready;
  // This rank's rows of K (all of them on one rank), in the compact
  // numbering of the free elements; hypre distributes by row ranges.
  const NetworkLaplacian::CompactRows A = K.compact_rows();
  if (A.total > std::numeric_limits<HYPRE_Int>::max())
    throw InputError("amg preconditioner: " + std::to_string(A.total) +
                     " unknowns exceed the 32-bit index of Debian's hypre");
  compact_.assign(K.size(), -1);
  if (A.total == 0) return;  // nothing free: M is empty, apply() leaves z = 0
  for (std::size_t r = 0; r < K.size(); ++r) {
    const std::int64_t c = A.compact[K.row_element(r)];
    if (c >= 0) compact_[r] = c - A.first;
  }
  Hypre& h = *h_;
  const std::size_t m = A.offset.size() - 1;
  h.rows.resize(m);
  std::iota(h.rows.begin(), h.rows.end(), static_cast<HYPRE_BigInt>(A.first));
  h.buffer.assign(m, 0.0);
  std::vector<HYPRE_Int> row_sizes(m);
  for (std::size_t i = 0; i < m; ++i) row_sizes[i] = static_cast<HYPRE_Int>(A.offset[i + 1] - A.offset[i]);
  const std::vector<HYPRE_BigInt> columns(A.column.begin(), A.column.end());
  const MPI_Comm comm = K.communicator().handle();
  const HYPRE_BigInt first = static_cast<HYPRE_BigInt>(A.first), last = first + static_cast<HYPRE_BigInt>(m) - 1;
  check(HYPRE_IJMatrixCreate(comm, first, last, first, last, &h.matrix), "matrix create");
  HYPRE_IJMatrixSetObjectType(h.matrix, HYPRE_PARCSR);
  HYPRE_IJMatrixSetRowSizes(h.matrix, row_sizes.data());
  HYPRE_IJMatrixInitialize(h.matrix);
  check(HYPRE_IJMatrixSetValues(h.matrix, static_cast<HYPRE_Int>(m), row_sizes.data(), h.rows.data(), columns.data(),
                                A.value.data()),
        "matrix set values");
  check(HYPRE_IJMatrixAssemble(h.matrix), "matrix assemble");
  HYPRE_IJMatrixGetObject(h.matrix, reinterpret_cast<void**>(&h.A));
  for (HYPRE_IJVector* v : {&h.rhs, &h.solution}) {
    HYPRE_IJVectorCreate(comm, first, last, v);
    HYPRE_IJVectorSetObjectType(*v, HYPRE_PARCSR);
    HYPRE_IJVectorInitialize(*v);
    HYPRE_IJVectorSetValues(*v, static_cast<HYPRE_Int>(m), h.rows.data(), h.buffer.data());
    HYPRE_IJVectorAssemble(*v);
  }
  HYPRE_IJVectorGetObject(h.rhs, reinterpret_cast<void**>(&h.b));
  HYPRE_IJVectorGetObject(h.solution, reinterpret_cast<void**>(&h.x));

  HYPRE_BoomerAMGCreate(&h.amg);
  HYPRE_BoomerAMGSetPrintLevel(h.amg, 0);
  HYPRE_BoomerAMGSetCoarsenType(h.amg, 10);   // HMIS
  HYPRE_BoomerAMGSetInterpType(h.amg, 6);     // extended+i
  HYPRE_BoomerAMGSetPMaxElmts(h.amg, 4);
  HYPRE_BoomerAMGSetAggNumLevels(h.amg, 1);
  HYPRE_BoomerAMGSetStrongThreshold(h.amg, 0.25);
  HYPRE_BoomerAMGSetRelaxType(h.amg, 6);      // hybrid symmetric Gauss-Seidel
  HYPRE_BoomerAMGSetNumSweeps(h.amg, 1);
  HYPRE_BoomerAMGSetMaxIter(h.amg, 1);        // one V-cycle per application
  HYPRE_BoomerAMGSetTol(h.amg, 0.0);
  check(HYPRE_BoomerAMGSetup(h.amg, h.A, h.b, h.x), "BoomerAMG setup");
  setup_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

AmgPreconditioner::~AmgPreconditioner() {
  if (h_->amg) HYPRE_BoomerAMGDestroy(h_->amg);
  if (h_->rhs) HYPRE_IJVectorDestroy(h_->rhs);
  if (h_->solution) HYPRE_IJVectorDestroy(h_->solution);
  if (h_->matrix) HYPRE_IJMatrixDestroy(h_->matrix);
}

void AmgPreconditioner::apply(const std::vector<double>& r, std::vector<double>& z) const {
  Hypre& h = *h_;
  const std::size_t n = compact_.size();
  if (!h.amg) {
    z.assign(n, 0.0);
    return;
  }
  const HYPRE_Int m = static_cast<HYPRE_Int>(h.rows.size());
  for (std::size_t i = 0; i < n; ++i)
    if (compact_[i] >= 0) h.buffer[compact_[i]] = r[i];
  HYPRE_IJVectorSetValues(h.rhs, m, h.rows.data(), h.buffer.data());
  HYPRE_ParVectorSetConstantValues(h.x, 0.0);  // M r, not a correction of an old z
  check(HYPRE_BoomerAMGSolve(h.amg, h.A, h.b, h.x), "V-cycle");
  HYPRE_IJVectorGetValues(h.solution, m, h.rows.data(), h.buffer.data());
  z.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    if (compact_[i] >= 0) z[i] = h.buffer[compact_[i]];
}

}  // namespace ohm

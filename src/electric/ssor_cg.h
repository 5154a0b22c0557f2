#pragma once
// "ssor-cg": the conjugate gradient preconditioned by symmetric successive
// over-relaxation, applied by Eisenstat's trick (S. C. Eisenstat, SIAM J.
// Sci. Stat. Comput. 2 (1981) 1-4; Saad, Iterative Methods, sec. 9.2.2), so
// that an iteration costs about one product with K instead of two.
//
// Split K's free rows as K = D + L + U + E: D the diagonal, L and U the
// couplings to rows swept earlier and later, E those to other ranks' rows,
// which are swept apart (on one rank E = 0, below). With
// D~ = D / omega the preconditioner is
//   M = (D~ + L) D~^-1 (D~ + U)                     (SSOR; block SSOR with E)
// and CG runs on the transformed system, preconditioned by the diagonal D~:
//   A^ x^ = b^,  A^ = (D~ + L)^-1 K (D~ + U)^-1,  b^ = (D~ + L)^-1 b,
//   x = (D~ + U)^-1 x^.
// Since K = (D~ + L) + (D~ + U) + (D - 2 D~) + E,
//   A^ v = t + (D~ + L)^-1 (v + (D - 2 D~) t + E t),  t = (D~ + U)^-1 v:
// one backward and one forward sweep, each over half the couplings. The
// tolerance applies to the residual of the original system,
// r = b - K x = (D~ + L) r^.
//
// A rank cuts its rows into parts and a separator, so that threads share
// the sweeps without changing M: the order of the slabs across the field
// (cut_levels; without them the base order, below) is cut into ranges of
// about equal length, each ending at a change of level, each part keeps
// its rows in the base order (the slabs, or on a lattice the element
// order, the same matrix there), and every row of a part coupled to an
// earlier part moves into the separator, last, in the base order. No two
// parts are then coupled, so forward the parts are swept side by side and
// the separator after them (its couplings to the parts are lower ones),
// backward the separator first (the parts' couplings to it are upper
// ones): exactly SSOR on the order "part 0, part 1, ..., separator", each
// row's sums the same couplings in the same order, so the same bits on
// any thread count. The number of parts is fixed by the row count, not the
// thread count (parts_for: one below 2^15 rows, else max(2, ceil(n /
// 2^19))). Iterations on the 974 400-element lattice (tolerance 1e-10): 119
// as one part, 123 in two, 136 in four, 154 in eight, where blocks that
// drop the couplings between them (block Jacobi: the scheme before, still
// that between ranks) took 144 in two blocks of 2^19 rows and 169 in
// four; on the 95 511-element lattice 71 in two parts as in one (parts cut
// along the curve instead: 79), on the 20 000 packing 66 against 62
// (benchmarks/README.md, "Parts and their separator").
//
// Inside a block the rows are swept by increasing level where the caller
// gives levels (SolverSettings::sweep_levels; ties in element order) and
// they split the couplings more evenly than the element order (a smaller
// imbalance v, below: ssor_setup), else in element order. solve_electric
// gives slabs across the imposed field (sweep_order.h): a forward sweep
// then carries a correction from one electrode's side to the other's in
// one pass, where the Morton curve turns back at every cell. On the
// packings of the paper's cylinder (1 thread, tolerance 1e-10) 41
// iterations instead of 49 at 5000 elements, 62 instead of 73 at 20 000,
// 101 instead of 127 at 10^5 (v 0.019 against 0.040 at 5000); whole
// solve_electric calls 0.89 and 0.87 of the curve's time at 5000 and
// 20 000 (benchmarks/README.md, "Sweeps across the field"). On a
// simple-cubic lattice the Morton curve already runs every bond from its
// lower to its higher coordinate, as the slabs do: L and U hold the same
// couplings, M is the same matrix, v the same bits, and the curve is kept.
// Within that order (the base order, which fixes L and U) each row has a
// depth: one more than the deepest row its lower couplings reach, 0 for a
// row without any. Rows of one depth are not coupled to each other, so
// the sweeps take the rows by depth (ties in the base order) without
// changing L, U or M, and sweep up to `lanes` consecutive rows of one
// depth at once: a chunk, whose couplings are stored slot by slot, lane by
// lane, padded to its longest row (split_couplings). The 5000-element
// packing has 171 depths of ~29 rows: 1319 chunks, 1.16 stored couplings
// per coupling. Where the CPU has AVX2 a chunk is one 256-bit vector, else
// its rows run one by one: the same operations, so the same bits. Against
// the padded rows this replaced, whole solve_electric calls with ssor-cg,
// 1 thread, the packings of 5000, 20 000 and 10^5 elements and the 95 511
// lattice: the iterations 0.87, 0.70, 0.63 and 0.83 of the time, the
// whole calls 0.97, 0.78, 0.74 and 0.93, the set-up costing more
// (benchmarks/README.md, "Four rows at a time").
// The transformed system numbers its rows in sweep order (sweep_row):
// apply, scaled_diagonal, the output of forward_sweep and upper_product
// and the input of backward_sweep; their other vectors are in K's order.
//
// The relaxation factor, unless given: omega = 2 / (1 + 2 sqrt(X)), after
// Axelsson's optimal omega 2 / (1 + 2 sqrt((1/2 + delta) mu)) for SSOR-PCG
// (Iterative Solution Methods, sec. 7.4; mu the smallest eigenvalue of
// D^-1 K, delta how far L D^-1 U strays from D / 4), with X the largest of
// three estimates, each read from K in one pass (automatic_relaxation):
//   16 n^(-2/3)   a regular mesh of n unknowns (mu ~ h^2): omega -> 2 as
//                 it refines;
//   s / 2         s the share of the diagonal that is not coupling between
//                 unknowns (imposed neighbours, a diagonal shift such as an
//                 implicit heat step's C / dt), which raises mu;
//   1.5 v         v the imbalance of the split: the coupling-weighted mean
//                 of (f_i - 1/2)^2, f_i the share of row i's couplings that
//                 go to rows swept later. 0 on a lattice in curve order
//                 (half of each row's bonds go forward); ~0.04 on a random
//                 packing along the curve, whose best omega there stays
//                 near 1.35 at every size, and ~0.02 in slabs.
// 16 was fitted on the lattices and 1.5 on the packings of the paper's
// cylinder (1 thread, tolerance 1e-10); the shift term was checked on
// shifted systems, not fitted (benchmarks/README.md, "Relaxation factor").
// Iterations at omega = 1.0 / 1.3 / 1.5 / 1.7 / 1.8 / 1.9, and at the
// automatic omega:
//   5000 packed       54 /  49 /  50 /  62 /  71 /  91  -> omega 1.34: 49
//   100 000 packed   143 / 128 / 129 / 153 / 184 / 237  -> omega 1.35: 127
//   95 511 lattice   123 / 100 /  83 /  71 /  70 /  86  -> omega 1.70: 71
//   974 400 lattice  307 / 248 / 207 / 165 / 150 / 154  -> omega 1.85: 144
// (omega = 2 / (1 + 8 n^(-1/3)) alone, the rule before the other two
// terms, gave the 100 000 packing 1.71 and 154 iterations). Jacobi's cg
// needs 134, 334, 340 and 590.
//
// "deflated-ssor-cg" runs the same CG on the deflated system P K x = P b,
// P = I - K Z E^-1 Z^T (deflation.h), whose smoothest errors, those that
// are constant on each aggregate of rows, a coarse solve takes out: SSOR
// leaves them to the iterations, more of them the larger the domain. In
// the transformed system A^ v = (D~ + L)^-1 P K (D~ + U)^-1 v, and since
// P K t = K t - K Z E^-1 (K Z)^T t, the forward sweep's sums take K Z y
// (y the coarse solution of (K Z)^T t, t from the backward sweep) as well:
// a product costs two passes over K Z (about two entries a row) and a
// coarse solve more. The right-hand side is P b, and the answer
// x + Z E^-1 Z^T (b - K x). Measured (benchmarks/README.md, "Deflation"):
// 144 iterations become 57 on the 974 400-element lattice and 71 become 30
// on the 95 511 one, whole solves in 0.69-0.97 and 0.83-1.0 of the time;
// at 5000 elements the two passes and the coarse set-up cost more than
// the iterations save (1.12-1.27). The CG solves for the correction of
// its start and stops relative to b, not to the deflated P b (ssor_cg).
// On several ranks each rank keeps its rows' part of Z and K Z and every
// rank solves the same coarse system (deflation.h): 150 iterations of
// ssor-cg become 57 on the 974 400-element lattice on two ranks, as on
// one (benchmarks/README.md, "Deflation on two ranks").
//
// On several ranks each rank sweeps its own rows as one rank does, cut
// into parts and their separator by the same rule (parts_for on its row
// count), so that its threads share its sweeps; the couplings to other
// ranks' rows (E, through t's ghosts exchanged by K's halo) are applied
// after the backward sweep, as block Jacobi between the ranks. Before,
// each rank cut its rows into blocks of 2^19 rows with block Jacobi
// between them too, and swept a rank of fewer rows on one thread. The
// blocks follow the ranks, so the answer agrees with one rank's to the
// tolerance, not to the bit (as for amg-cg); on a rank's thread count it
// does not depend. On the ranks' shares of the domain (parallel/subdomain.h)
// the parts and sums are the same, and so are the bits of a solve on the
// whole domain's rows on the same ranks.
#include <cstdint>
#include <memory>
#include <vector>

#include "electric/deflation.h"
#include "electric/linear_operator.h"
#include "electric/network_laplacian.h"
#include "electric/solvers.h"

namespace ohm {

struct SweepView;

class SsorSystem final : public LinearOperator {
 public:
  // block_rows: the automatic choice (parts_for).
  static constexpr std::size_t default_block_rows = 0;
  // Rows per part above 2^20 rows.
  static constexpr std::size_t part_rows = 524288;
  // A rank cuts its rows into two parts or more from this many rows.
  static constexpr std::size_t fewest_rows_cut = 32768;
  // The parts a rank's `rows` are cut into (one rank or several): as many
  // as block_rows asks (ceil(rows / block_rows)), or automatically one
  // below fewest_rows_cut, else max(2, ceil(rows / part_rows)).
  static std::size_t parts_for(std::size_t rows, std::size_t block_rows);
  // The block_rows that cut `rows` into at most `parts` parts (0: the
  // automatic choice, default_block_rows).
  static std::size_t rows_per_part(std::size_t rows, std::size_t parts);
  // The parts this rank's rows are cut into (1 where they are not).
  std::size_t parts() const { return blocks() - (separator_ ? 1 : 0); }
  // Rows swept together: up to this many consecutive rows of one depth.
  static constexpr std::size_t lanes = 4;

  // omega in (0, 2): the relaxation factor (1: symmetric Gauss-Seidel);
  // block_rows: rows per part (smaller only to test or measure them;
  // default_block_rows: parts_for's choice);
  // levels: null, or one per element of K's graph: each block's rows
  // ordered by increasing level (ties in row order), which fixes L and U,
  // then swept by depth in that order (above);
  // sweeps: four rows at once in the CPU's 256-bit vectors where it has
  // them (AVX2), else (or row_by_row) lane by lane: the same operations in
  // the same order, so the same bits. (A named choice, not a bool: a
  // pointer such as levels must not pass for it.)
  enum class Sweeps { wide, row_by_row };
  // reuse: refillable keeps what refill (below) needs: each stored
  // coupling's bond (4 bytes more per stored coupling), a copy of the free
  // elements and the bonds between free elements that do not conduct (one
  // rank, the whole domain; on several ranks or a share refill declines).
  // Building it so takes 1.15 of the time (5000 and 20 000 packed elements).
  enum class Reuse { once, refillable };
  // cut_levels: one per element of K's graph, the levels a rank's parts
  // are cut along (each part a range of them), or null: levels (or, without
  // them, the element order). Given apart from levels where the sweeps keep
  // the element order inside each part (ssor_setup: a lattice, whose curve
  // is the slabs' matrix) while the parts are cut across the field.
  SsorSystem(const NetworkLaplacian& K, double omega, std::size_t block_rows = default_block_rows,
             const std::vector<std::int32_t>* levels = nullptr, Sweeps sweeps = Sweeps::wide,
             Reuse reuse = Reuse::once, const std::vector<std::int32_t>* cut_levels = nullptr);
  ~SsorSystem();
  SsorSystem(const SsorSystem&) = delete;  // original_residual_ refers to this object
  SsorSystem& operator=(const SsorSystem&) = delete;
  // This system made again for K, as the constructor would with the same
  // arguments, where K differs from the K it was built on only in its
  // conductances (not in which conduct) and its diagonal: the split's
  // order, depths, chunks and columns are kept and only the values written
  // again (the same bits as a new system), in 0.23 of the time of building
  // it. False, the system unchanged, where anything else differs: the
  // graph's rows, the block size and the levels (a 64-bit hash), the free
  // elements, which couplings conduct, K on several ranks or a share (not
  // kept there yet), or a system not built refillable.
  bool refill(const NetworkLaplacian& K, double omega, std::size_t block_rows = default_block_rows,
              const std::vector<std::int32_t>* levels = nullptr, const std::vector<std::int32_t>* cut_levels = nullptr);
  std::size_t size() const override { return n_; }
  // y = A^ v.
  void apply(const std::vector<double>& v, std::vector<double>& y) const override;
  // The CG's update of its direction in the backward sweep, p . A^ p in the
  // forward one (linear_operator.h; 5000 packed elements: 35.7 us per
  // iteration against 37.5); the few reduction blocks that an edge of a
  // sweep block cuts are summed after the sweep, in row order.
  bool fuses_direction(std::size_t sum_block) const override;
  void apply_with_direction(const DirectionPasses& passes, std::vector<double>& p,
                            std::vector<double>& q) const override;

  // b^ = (D~ + L)^-1 b, and x = (D~ + U)^-1 x^ (the output another vector
  // than the input).
  void forward_sweep(const std::vector<double>& b, std::vector<double>& b_hat) const;
  void backward_sweep(const std::vector<double>& x_hat, std::vector<double>& x) const;
  // Deflation of the smoothest errors ("deflated-ssor-cg", deflation.h):
  // aggregates of K's rows, the cells where given (one per element of K's
  // graph), else grown from the graph up to `rows` rows; rows 0: none. On one
  // rank or several (on a share with its cells). refill drops it (deflate
  // again for the new K).
  void deflate(const NetworkLaplacian& K, std::size_t rows, const std::vector<std::int32_t>* cells = nullptr);
  const Deflation* deflation() const { return deflation_.get(); }
  std::size_t deflation_rows() const { return deflation_ ? deflation_rows_ : 0; }
  // The solve's two ends: b^ = (D~ + L)^-1 P b (P = I - K Z E^-1 Z^T with
  // deflation, else I), and the answer x = (D~ + U)^-1 x^, plus with
  // deflation Z E^-1 Z^T (b - K (D~ + U)^-1 x^). b and x in K's order.
  void transformed_rhs(const std::vector<double>& b, std::vector<double>& b_hat) const;
  // With deflation, the coarse solution of K d = r taken into x: c = E^-1
  // Z^T r, x += Z c, r -= K Z c (K's order).
  void coarse_correction(std::vector<double>& r, std::vector<double>& x) const;
  void original_solution(const std::vector<double>& b, const std::vector<double>& x_hat,
                         std::vector<double>& x) const;
  // x^ = (D~ + U) x: a starting guess moved into the transformed system.
  void upper_product(const std::vector<double>& x, std::vector<double>& x_hat) const;
  // D~ (zero outside the system): the diagonal preconditioner of A^.
  const std::vector<double>& scaled_diagonal() const { return scaled_diagonal_; }
  // Blocks of this rank's rows (0 on a rank with none), and the first
  // sweep position of block b (b = blocks(): the end). With a separator
  // (rows cut into parts), the last block is it.
  std::size_t blocks() const { return block_first_.size() - 1; }
  std::size_t block_start(std::size_t b) const { return block_first_[b]; }
  bool separated() const { return separator_; }
  // Whether block b is the separator, and its rows (0 without one).
  bool is_separator(std::size_t b) const { return separator_ && b + 1 == blocks(); }
  std::size_t separator_rows() const { return separator_ ? n_ - block_first_[blocks() - 1] : 0; }
  // Whether the sweeps run in 256-bit vectors.
  bool wide() const { return wide_; }
  // Groups of rows swept together, and the lower and upper couplings they
  // store (padding included).
  std::size_t chunks() const { return chunk_first_.size() - 1; }
  std::size_t stored_couplings() const { return lower_.column.size() + upper_.column.size(); }
  // The relaxation factor omega.
  double relaxation() const { return omega_; }
  // The local row swept at-th (the transformed system's row at).
  std::size_t sweep_row(std::size_t at) const { return static_cast<std::size_t>(sweep_row_[at]); }
  // r = (D~ + L) r^: maps a residual of the transformed system to K's.
  const LinearOperator& original_residual() const { return original_residual_; }

 private:
  class LowerProduct final : public LinearOperator {
   public:
    explicit LowerProduct(const SsorSystem& s) : s_(s) {}
    std::size_t size() const override { return s_.n_; }
    void apply(const std::vector<double>& r_hat, std::vector<double>& r) const override;

   private:
    const SsorSystem& s_;
  };

  // out = A^ v; with passes, v is updated first and the partials summed.
  void product(const double* v, double* out, const DirectionPasses* passes, double* p) const;
  // With deflation: swept (in sweep order) less its coarse part, P swept =
  // swept - K Z c with c = E^-1 Z^T swept, left in coarse_.
  void take_coarse_part(std::vector<double>& swept) const;
  // y = (D~ + L)^-1 swept, swept in sweep order.
  void forward_rows(const std::vector<double>& swept, std::vector<double>& y) const;
  // t = (D~ + U)^-1 in, and with passes in = p, updated row by row before it is read.
  void backward_rows(const double* in, double* t, const DirectionPasses* passes, double* p) const;
  // out = (D~ + L) x (lower) or (D~ + U) x.
  void triangle_product(bool lower, const std::vector<double>& x, std::vector<double>& out) const;
  void split_couplings(const NetworkLaplacian& K, std::size_t g0, const std::vector<index_t>& base_row);
  // This rank's base_row cut into `parts` and their separator (block_first_, separator_).
  // (cut_levels == levels: base_row is already in their order.)
  void cut_into_parts(const NetworkLaplacian& K, std::size_t g0, std::size_t parts,
                      const std::vector<std::int32_t>* levels, const std::vector<std::int32_t>* cut_levels,
                      std::vector<index_t>& base_row);
  // The partials of p . q over the reduction blocks that an edge of a
  // sweep block cuts (the sweeps sum only those inside one).
  void sum_cut_partials(const double* p, const double* q, const DirectionPasses& passes) const;
  // body(block) for each block in a sweep's order (backward or forward).
  template <class Body>
  void in_sweep_order(bool backward, Body&& body) const;
  // Sweep position at's D~ = D / omega, 1 / D~ and D - 2 D~ from its
  // diagonal d; zero outside the system (d = 0, or not free).
  void scale_row(std::size_t at, double d);
  SweepView view() const;
  // swept[at] = local[sweep_row(at)], and back.
  void to_sweep_order(const std::vector<double>& local, std::vector<double>& swept) const;
  void from_sweep_order(const double* swept, double* local) const;

  // The lower or upper couplings (conductances c > 0; K's entries are -c),
  // chunk after chunk: a chunk of w <= lanes rows stores s slots of lanes
  // entries, entry (slot h, lane l) at start[chunk] + lanes h + l, s the
  // most couplings any of its rows has. A row with fewer fills its lane up
  // with conductance 0, its column the block's first row going forward and
  // its last going back: rows with no couplings of that kind, which each
  // sweep writes first.
  struct Lanes {
    std::vector<index_t> column;
    std::vector<double> conductance;
    std::vector<index_t> bond;  // each entry's bond in K's graph, -1 for padding (refill)
    std::vector<std::int64_t> start;  // per chunk, then the total
  };
  // Couplings to other blocks (or ranks), row after row in sweep order
  // (row_start empty where there are none).
  struct Between {
    std::vector<index_t> column;
    std::vector<double> conductance;
    std::vector<index_t> bond;
    std::vector<std::int64_t> row_start;  // per row, then the total
  };

  std::size_t n_ = 0;                     // this rank's rows
  double omega_ = 1.0;
  bool wide_ = false;
  std::vector<index_t> sweep_row_;        // the local row swept at-th
  const Halo* halo_ = nullptr;            // several ranks: K's ghosts
  // First base position of each block, then n_; with a separator, the
  // last block is it.
  std::vector<std::size_t> block_first_;
  bool separator_ = false;
  std::vector<std::size_t> block_chunk_;  // first chunk of each block, then chunks()
  std::vector<index_t> chunk_first_;      // first sweep position of each chunk, then n_
  Lanes lower_, upper_;
  Between between_;
  std::vector<double> scaled_diagonal_;   // D~ = D / omega, 0 outside the system
  std::vector<double> inverse_scaled_;    // 1 / D~, 0 outside the system
  std::vector<double> diagonal_shift_;    // D - 2 D~
  mutable std::vector<double> t_, y_;     // sweep buffers of apply(), in sweep order
  // Several ranks: t in K's numbering (this rank's rows from
  // exchange_slot_, then its ghosts), where the halo exchanges it.
  bool on_share_ = false;
  std::size_t exchange_slot_ = 0;
  mutable std::vector<double> exchanged_t_;
  LowerProduct original_residual_{*this};
  // Deflation, its aggregates' rows, and the product's K Z y (sweep order)
  // with the coarse y it came from.
  std::unique_ptr<Deflation> deflation_;
  std::size_t deflation_rows_ = 0;
  mutable std::vector<double> deflated_, coarse_;
  // What refill compares (one rank): K's free elements, first row and
  // first element, the structure's hash, and the bonds between free
  // elements that did not conduct.
  bool refillable_ = false;
  std::vector<char> free_;
  std::vector<index_t> idle_;
  std::size_t first_row_ = 0, graph_first_ = 0;
  std::uint64_t structure_ = 0;
};

// The automatic omega (above) for n unknowns, the diagonal's share s not
// coupling unknowns, and the split's imbalance v.
double automatic_relaxation(std::size_t unknowns, double shift = 0.0, double imbalance = 0.0);

// The "ssor-cg" row of the solver registry: rhs and x whole vectors (every
// element) on every rank, x the warm start on entry and the solution on
// exit (gathered to every rank); report.residual is that of K u = rhs; the
// parts of settings.sweep_parts.
SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings);
// The same with parts of block_rows rows.
SolveReport ssor_cg(const NetworkLaplacian& K, const std::vector<double>& rhs, std::vector<double>& x,
                    const SolverSettings& settings, std::size_t block_rows);
// What ssor_cg sets up on K: the relaxation factor, settings.relaxation or
// the automatic one for K's free elements; and the sweep levels it uses,
// settings.sweep_levels where they split K's rows clearly more evenly
// than the element order (an imbalance v below three quarters of the
// element order's, above), else null. Both are the
// same on every rank, and the same bits as on one.
struct SsorSetup {
  double relaxation = 0.0;
  const std::vector<std::int32_t>* levels = nullptr;
  // settings.sweep_levels: where a rank cuts its rows into parts, they are
  // cut along these even where the sweeps keep the element order (levels
  // null): parts along the curve took 79 iterations on the 95 511 lattice
  // against 71 across the field.
  const std::vector<std::int32_t>* cut_levels = nullptr;
};
SsorSetup ssor_setup(const NetworkLaplacian& K, const SolverSettings& settings);
// ssor_setup(K, settings).relaxation.
double relaxation_for(const NetworkLaplacian& K, const SolverSettings& settings);
// The same solve on a system built before (for several solves on one K).
SolveReport ssor_cg(const SsorSystem& A, const NetworkLaplacian& K, const std::vector<double>& rhs,
                    std::vector<double>& x, const SolverSettings& settings);

}  // namespace ohm

#pragma once
// The ranks a distributed solve runs on (Open MPI; DESIGN 3), and the few
// collective operations the solvers need. Communicator::self() is one rank
// and makes no MPI call, so serial code paths never touch MPI.
//
// Reductions are reproducible: ranks own whole blocks of the element range
// (parallel/partition.h); each rank sums its blocks, every block's partial is
// gathered to every rank and the partials are added in block order. The
// result is the one-rank sum bit for bit, whatever the rank count, at the
// price of gathering ~1024 doubles per reduction instead of one
// (MPI_Allreduce would be O(1) but its rounding depends on the rank count).
#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "parallel/partition.h"

namespace ohm {

class Communicator {
 public:
  static const Communicator& self();
  // MPI_COMM_WORLD; one rank (self) when MPI has not been initialised.
  static const Communicator& world();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  // For MPI calls made directly (halo, hypre): collective like the rest.
  MPI_Comm handle() const {
    require_all("an MPI call");
    return comm_;
  }

  // The partition of n elements over these ranks.
  Partition partition(std::size_t n) const { return make_partition(n, size_); }

  // Reproducible sums of k series at once over a range partitioned by p.
  // partials holds this rank's block partials, series after series (k x its
  // block count); the result is, for each series, the sum of every rank's
  // partials in block order.
  void ordered_sums(const double* partials, const Partition& p, int k, double* totals) const;

  // Every rank's owned range [p.begin(r), p.end(r)) of `local` into `full`
  // (full length n): afterwards all ranks hold the whole vector. `local` may
  // be this rank's slice of `full` itself.
  void allgather(const double* local, const Partition& p, double* full) const;

  // Runs `work` on rank 0 only (writing a file: one writer; making a domain
  // for all), then tells every rank how it went: if it threw, every rank
  // throws the same message (rank 0 its own exception; the others an
  // InputError if it was one, else a FileError, saying that rank 0 `role`),
  // so no rank goes on as if the file or the domain existed. While rank 0
  // does `work` alone, the other ranks wait for its end: a collective call
  // made inside it (a script's function calling the scene from within
  // domain:select) throws there instead of waiting forever.
  void on_first_rank(const std::function<void()>& work, const char* role = "writes for all ranks") const;

  // Every rank's values, one rank's after another in rank order (on one
  // rank: `mine`).
  std::vector<double> concatenate(const std::vector<double>& mine) const;
  std::vector<std::int64_t> concatenate(const std::vector<std::int64_t>& mine) const;
  // The same on rank 0 only (the others get nothing): what one writer needs.
  std::vector<double> concatenate_on_first(const std::vector<double>& mine) const;
  // Every rank's values, sorted, each once.
  std::vector<std::int64_t> union_of(std::vector<std::int64_t> mine) const;
  // The sum over the ranks (exact: integers).
  std::uint64_t total(std::uint64_t mine) const;
  // The sum over the ranks, in rank order (each rank's value gathered):
  // the same bits on every rank, for a given number of ranks.
  double ordered_total(double mine) const;
  // The largest value over the ranks (exact).
  double largest(double mine) const;
  // The largest of each entry over the ranks (exact), in place: several
  // values in one reduction. Every rank passes as many.
  void largest(std::vector<double>& mine) const;

  // Rank `root`'s value on every rank (the others' `mine` is not read).
  double sent_by(int root, double mine) const;
  // A message of bytes (a share, a whole domain: parallel/distributed_domain.h),
  // from one rank to another, or from rank 0 to every rank (the others'
  // `message` is replaced). Any length: sent in pieces below 2^31 bytes.
  void send(int to, const std::vector<std::byte>& message) const;
  std::vector<std::byte> receive(int from) const;
  void broadcast(std::vector<std::byte>& message) const;
  // True on every rank if `mine` is true on any.
  bool any(bool mine) const;

  // Throws InputError naming `what` unless every rank passed the same value.
  void check_same(std::uint64_t value, const char* what) const;

 private:
  Communicator(MPI_Comm comm, int rank, int size) : comm_(comm), rank_(rank), size_(size) {}
  // Throws InputError naming `what` if this rank is inside on_first_rank's
  // work, where the other ranks cannot join a collective.
  void require_all(const char* what) const;
  mutable bool alone_ = false;
  MPI_Comm comm_;
  int rank_, size_;
  // Gather layouts and buffer, kept between calls (collectives run on the
  // master thread only: MPI_THREAD_FUNNELED).
  mutable std::vector<int> counts_, offsets_;
  mutable std::vector<double> gathered_;
};

}  // namespace ohm

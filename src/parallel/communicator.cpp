#include "parallel/communicator.h"

#include <algorithm>
#include <exception>
#include <memory>
#include <string>

#include "core/error.h"

namespace ohm {

const Communicator& Communicator::self() {
  static const Communicator one(MPI_COMM_SELF, 0, 1);
  return one;
}

const Communicator& Communicator::world() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) return self();
  static const Communicator all = [] {
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return Communicator(MPI_COMM_WORLD, rank, size);
  }();
  return all;
}

void Communicator::ordered_sums(const double* partials, const Partition& p, int k, double* totals) const {
  require_all("a reduction");
  auto blocks_of = [&](int r) { return static_cast<int>((p.count(r) + p.block - 1) / p.block); };
  if (!distributed()) {
    const int blocks = blocks_of(0);
    for (int s = 0; s < k; ++s) {
      double t = 0.0;
      for (int c = 0; c < blocks; ++c) t += partials[s * blocks + c];
      totals[s] = t;
    }
    return;
  }
  // Reused buffers: this runs twice per CG iteration.
  std::vector<int>& counts = counts_;
  std::vector<int>& offsets = offsets_;
  counts.resize(size_);
  offsets.assign(size_ + 1, 0);
  for (int r = 0; r < size_; ++r) {
    counts[r] = blocks_of(r) * k;
    offsets[r + 1] = offsets[r] + counts[r];
  }
  std::vector<double>& all = gathered_;
  all.resize(static_cast<std::size_t>(offsets[size_]));
  MPI_Allgatherv(partials, counts[rank_], MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm_);
  for (int s = 0; s < k; ++s) {
    double t = 0.0;
    for (int r = 0; r < size_; ++r) {
      const int blocks = counts[r] / k;
      for (int c = 0; c < blocks; ++c) t += all[offsets[r] + s * blocks + c];
    }
    totals[s] = t;
  }
}

void Communicator::allgather(const double* local, const Partition& p, double* full) const {
  require_all("a gather");
  if (!distributed()) {
    if (full + p.begin(0) != local) std::copy(local, local + p.count(0), full + p.begin(0));
    return;
  }
  std::vector<int>& counts = counts_;
  std::vector<int>& offsets = offsets_;
  counts.resize(size_);
  offsets.resize(size_);
  for (int r = 0; r < size_; ++r) {
    counts[r] = static_cast<int>(p.count(r));
    offsets[r] = static_cast<int>(p.begin(r));
  }
  // A slice already in place in `full` is sent from there (MPI_IN_PLACE).
  const bool in_place = local == full + p.begin(rank_);
  MPI_Allgatherv(in_place ? MPI_IN_PLACE : local, counts[rank_], MPI_DOUBLE, full, counts.data(), offsets.data(),
                 MPI_DOUBLE, comm_);
}

void Communicator::on_first_rank(const std::function<void()>& work, const char* role) const {
  if (!distributed()) {
    work();
    return;
  }
  require_all("work on rank 0 alone");
  std::string message;
  std::exception_ptr failure;
  int input = 0;  // the failure was an InputError
  if (rank_ == 0) {
    try {
      alone_ = true;
      const std::unique_ptr<bool, void (*)(bool*)> together(&alone_, [](bool* b) { *b = false; });
      work();
    } catch (const std::exception& e) {
      failure = std::current_exception();
      message = e.what();
      if (message.empty()) message = "rank 0 failed";
      input = dynamic_cast<const InputError*>(&e) != nullptr;
    }
  }
  int header[2] = {static_cast<int>(message.size()), input};
  MPI_Bcast(header, 2, MPI_INT, 0, comm_);
  if (header[0] == 0) return;
  message.resize(static_cast<std::size_t>(header[0]));
  MPI_Bcast(message.data(), header[0], MPI_CHAR, 0, comm_);
  if (failure) std::rethrow_exception(failure);
  message += std::string(" (on rank 0, which ") + role + ")";
  if (header[1]) throw InputError(message);
  throw FileError(message);
}

namespace {
// Every rank's `mine` one after another in rank order, on every rank
// (root < 0) or on rank `root` only (the others get nothing).
template <class T>
std::vector<T> concatenated(const std::vector<T>& mine, MPI_Datatype type, MPI_Comm comm, int rank, int size,
                            int root) {
  const bool receives = root < 0 || rank == root;
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(receives ? size : 0), offsets(receives ? size + 1 : 0, 0);
  if (root < 0) MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  else MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm);
  for (std::size_t r = 0; r < counts.size(); ++r) offsets[r + 1] = offsets[r] + counts[r];
  std::vector<T> all(receives ? static_cast<std::size_t>(offsets[size]) : 0);
  if (root < 0)
    MPI_Allgatherv(mine.data(), count, type, all.data(), counts.data(), offsets.data(), type, comm);
  else
    MPI_Gatherv(mine.data(), count, type, all.data(), counts.data(), offsets.data(), type, root, comm);
  return all;
}
}  // namespace

std::vector<double> Communicator::concatenate_on_first(const std::vector<double>& mine) const {
  require_all("a gather");
  if (!distributed()) return mine;
  return concatenated(mine, MPI_DOUBLE, comm_, rank_, size_, 0);
}

std::vector<double> Communicator::concatenate(const std::vector<double>& mine) const {
  require_all("a gather");
  if (!distributed()) return mine;
  return concatenated(mine, MPI_DOUBLE, comm_, rank_, size_, -1);
}

std::vector<std::int64_t> Communicator::concatenate(const std::vector<std::int64_t>& mine) const {
  require_all("a gather");
  if (!distributed()) return mine;
  return concatenated(mine, MPI_INT64_T, comm_, rank_, size_, -1);
}

std::vector<std::int64_t> Communicator::union_of(std::vector<std::int64_t> mine) const {
  if (distributed()) mine = concatenate(mine);
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  return mine;
}

std::uint64_t Communicator::total(std::uint64_t mine) const {
  require_all("a reduction");
  if (distributed()) MPI_Allreduce(MPI_IN_PLACE, &mine, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return mine;
}

double Communicator::ordered_total(double mine) const {
  if (!distributed()) return mine;
  const std::vector<double> all = concatenate(std::vector<double>{mine});
  double total = all[0];
  for (std::size_t r = 1; r < all.size(); ++r) total += all[r];
  return total;
}

double Communicator::largest(double mine) const {
  require_all("a reduction");
  if (distributed()) MPI_Allreduce(MPI_IN_PLACE, &mine, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return mine;
}

void Communicator::largest(std::vector<double>& mine) const {
  require_all("a reduction");
  if (distributed())
    MPI_Allreduce(MPI_IN_PLACE, mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_MAX, comm_);
}

double Communicator::sent_by(int root, double mine) const {
  require_all("a broadcast");
  if (distributed()) MPI_Bcast(&mine, 1, MPI_DOUBLE, root, comm_);
  return mine;
}

void Communicator::require_all(const char* what) const {
  if (alone_)
    throw InputError(std::string(what) + " needs every rank, but rank 0 is doing work alone (writing a file, or "
                     "answering for the domain, as in domain:select's function), while the others wait for it: "
                     "call it outside that function");
}

namespace {
// MPI counts are int: a message goes in pieces of at most 1 GiB.
constexpr std::size_t message_piece = std::size_t{1} << 30;

int piece_length(std::size_t length, std::size_t at) {
  return static_cast<int>(std::min(message_piece, length - at));
}
}  // namespace

void Communicator::send(int to, const std::vector<std::byte>& message) const {
  require_all("a message to another rank");
  std::uint64_t length = message.size();
  MPI_Send(&length, 1, MPI_UINT64_T, to, 0, comm_);
  for (std::size_t at = 0; at < length; at += message_piece)
    MPI_Send(message.data() + at, piece_length(length, at), MPI_BYTE, to, 0, comm_);
}

std::vector<std::byte> Communicator::receive(int from) const {
  require_all("a message from another rank");
  std::uint64_t length = 0;
  MPI_Recv(&length, 1, MPI_UINT64_T, from, 0, comm_, MPI_STATUS_IGNORE);
  std::vector<std::byte> message(length);
  for (std::size_t at = 0; at < length; at += message_piece)
    MPI_Recv(message.data() + at, piece_length(length, at), MPI_BYTE, from, 0, comm_, MPI_STATUS_IGNORE);
  return message;
}

void Communicator::broadcast(std::vector<std::byte>& message) const {
  require_all("a broadcast");
  if (!distributed()) return;
  std::uint64_t length = message.size();
  MPI_Bcast(&length, 1, MPI_UINT64_T, 0, comm_);
  message.resize(length);
  for (std::size_t at = 0; at < length; at += message_piece)
    MPI_Bcast(message.data() + at, piece_length(length, at), MPI_BYTE, 0, comm_);
}

bool Communicator::any(bool mine) const {
  require_all("a reduction");
  if (!distributed()) return mine;
  int flag = mine ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_LOR, comm_);
  return flag != 0;
}

void Communicator::check_same(std::uint64_t value, const char* what) const {
  require_all("a check that the ranks agree");
  if (!distributed()) return;
  std::uint64_t low = value, high = value;
  MPI_Allreduce(MPI_IN_PLACE, &low, 1, MPI_UINT64_T, MPI_MIN, comm_);
  MPI_Allreduce(MPI_IN_PLACE, &high, 1, MPI_UINT64_T, MPI_MAX, comm_);
  if (low != high)
    throw InputError(std::string("the ranks disagree on ") + what + " (rank " + std::to_string(rank_) + " of " +
                     std::to_string(size_) + "): every rank must run the same script with the same arguments");
}

}  // namespace ohm

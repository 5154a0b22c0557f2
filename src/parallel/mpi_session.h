#pragma once
// MPI for the lifetime of main(): initialised once (threads funnelled through
// the master thread, OpenMP inside each rank), finalised on exit. One rank is
// the same code path as many.
namespace ohm {

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ends every rank of the job with this exit code (never a hang when one
  // rank fails and the others wait).
  [[noreturn]] static void abort_job(int code);

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace ohm

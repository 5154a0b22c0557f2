#pragma once
// Output that appears whole or not at all: write to a temporary file beside
// the target, then rename() it into place (atomic on POSIX within one file
// system). Until commit() the target, if it existed, is untouched; a writer
// that fails or throws leaves no temporary behind.
#include <string>

namespace ohm {

class AtomicOutput {
 public:
  explicit AtomicOutput(std::string target);  // throws FileError if the folder does not exist
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& temporary() const { return temporary_; }
  const std::string& target() const { return target_; }
  void commit();  // throws FileError if the rename fails

 private:
  std::string target_, temporary_;
  bool committed_ = false;
};

}  // namespace ohm

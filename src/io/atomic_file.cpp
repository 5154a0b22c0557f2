#include "io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "core/error.h"

namespace ohm {

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(target_).parent_path();
  if (!folder.empty() && !fs::is_directory(folder))
    throw FileError("cannot write '" + target_ + "': folder '" + folder.string() + "' does not exist");
  if (fs::is_directory(target_)) throw FileError("cannot write '" + target_ + "': it is a folder");
  temporary_ = target_ + ".partial-" + std::to_string(::getpid());
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temporary_.c_str());
}

void AtomicOutput::commit() {
  if (std::rename(temporary_.c_str(), target_.c_str()) != 0)
    throw FileError("cannot move '" + temporary_ + "' to '" + target_ + "'");
  committed_ = true;
}

}  // namespace ohm

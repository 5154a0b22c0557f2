#pragma once
// Thin RAII layer over the HDF5 C API: handles that close themselves, and
// typed read/write helpers whose errors name the file and the object.
// Datasets are chunked with the Fletcher-32 checksum filter, and files use
// the 1.10 format (checksummed metadata), so damage is detected on reading.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <vector>

namespace ohm::h5 {

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Silences HDF5's own error printing: we report errors ourselves.
void quiet_errors();

class File {
 public:
  static File create(const std::string& path);     // truncates
  static File open_read(const std::string& path);  // throws FileError naming the path
  hid_t id() const { return handle_.get(); }
  const std::string& path() const { return path_; }
  void close();  // flushes; throws FileError if that fails

  bool exists(const std::string& object) const;  // group or dataset, absolute path
  void create_group(const std::string& path);    // with its parents

  void write(const std::string& name, const std::vector<double>& data, std::vector<hsize_t> dims);
  void write(const std::string& name, const std::vector<std::int32_t>& data, std::vector<hsize_t> dims);
  void write(const std::string& name, const std::vector<std::int64_t>& data, std::vector<hsize_t> dims);
  // Reads a whole dataset; dims receives its shape. Throws FileError if it is
  // missing, of another class, or fails its checksum.
  std::vector<double> read_double(const std::string& name, std::vector<hsize_t>& dims) const;
  std::vector<std::int64_t> read_int(const std::string& name, std::vector<hsize_t>& dims) const;

  void attribute(const std::string& object, const std::string& name, double value);
  void attribute(const std::string& object, const std::string& name, const std::vector<double>& value);
  void attribute(const std::string& object, const std::string& name, const std::string& value);
  bool has_attribute(const std::string& object, const std::string& name) const;
  std::vector<double> read_attribute_doubles(const std::string& object, const std::string& name) const;
  double read_attribute_double(const std::string& object, const std::string& name) const;
  std::string read_attribute_string(const std::string& object, const std::string& name) const;

 private:
  File(Handle h, std::string path) : handle_(std::move(h)), path_(std::move(path)) {}
  void write_raw(const std::string& name, hid_t type, const void* data, const std::vector<hsize_t>& dims);
  [[noreturn]] void fail(const std::string& what) const;

  Handle handle_;
  std::string path_;
};

}  // namespace ohm::h5

#include "io/hdf5_file.h"

#include <algorithm>

#include "core/error.h"

namespace ohm::h5 {

void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

namespace {
constexpr hsize_t chunk_rows = 65536;

Handle link_creation_with_parents() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}
}  // namespace

File File::create(const std::string& path) {
  quiet_errors();
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // The 1.10 format checksums its metadata, so a damaged header is noticed.
  H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!f.valid()) throw FileError("cannot create HDF5 file '" + path + "'");
  return File(std::move(f), path);
}

File File::open_read(const std::string& path) {
  quiet_errors();
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw FileError("'" + path + "' is not an HDF5 file (missing, unreadable or damaged header)");
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) throw FileError("cannot open HDF5 file '" + path + "' (damaged or truncated?)");
  return File(std::move(f), path);
}

void File::close() {
  if (handle_.valid() && H5Fflush(handle_.get(), H5F_SCOPE_GLOBAL) < 0) fail("cannot flush the file");
  handle_.reset();
}

void File::fail(const std::string& what) const { throw FileError(path_ + ": " + what); }

bool File::exists(const std::string& object) const {
  std::string partial;
  std::size_t pos = 1;
  while (pos <= object.size()) {
    const std::size_t next = std::min(object.find('/', pos), object.size());
    partial = object.substr(0, next);
    if (H5Lexists(id(), partial.c_str(), H5P_DEFAULT) <= 0) return false;
    pos = next + 1;
  }
  return true;
}

void File::create_group(const std::string& path) {
  const Handle lcpl = link_creation_with_parents();
  Handle g(H5Gcreate2(id(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail("cannot create group " + path);
}

void File::write_raw(const std::string& name, hid_t type, const void* data, const std::vector<hsize_t>& dims) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (total > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = std::min<hsize_t>(dims[0], chunk_rows);
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_fletcher32(dcpl.get());
  }
  const Handle lcpl = link_creation_with_parents();
  Handle set(H5Dcreate2(id(), name.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail("cannot create dataset " + name);
  if (total > 0 && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write dataset " + name);
}

void File::write(const std::string& name, const std::vector<double>& data, std::vector<hsize_t> dims) {
  write_raw(name, H5T_NATIVE_DOUBLE, data.data(), dims);
}
void File::write(const std::string& name, const std::vector<std::int32_t>& data, std::vector<hsize_t> dims) {
  write_raw(name, H5T_NATIVE_INT32, data.data(), dims);
}
void File::write(const std::string& name, const std::vector<std::int64_t>& data, std::vector<hsize_t> dims) {
  write_raw(name, H5T_NATIVE_INT64, data.data(), dims);
}

namespace {
template <class T>
std::vector<T> read_dataset(const File& file, const std::string& name, std::vector<hsize_t>& dims,
                            H5T_class_t expected, hid_t memory_type, const char* kind) {
  if (!file.exists(name)) throw FileError(file.path() + ": missing dataset " + name);
  Handle set(H5Dopen2(file.id(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw FileError(file.path() + ": cannot open dataset " + name);
  Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != expected)
    throw FileError(file.path() + ": dataset " + name + " is not " + kind);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw FileError(file.path() + ": dataset " + name + " has a damaged shape");
  dims.assign(static_cast<std::size_t>(rank), 0);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  std::vector<T> data(total);
  if (total > 0 && H5Dread(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    throw FileError(file.path() + ": dataset " + name + " cannot be read (checksum failed: the file is damaged)");
  return data;
}

Handle open_object(const File& file, const std::string& object) {
  Handle o(H5Oopen(file.id(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.valid()) throw FileError(file.path() + ": missing object " + object);
  return o;
}
}  // namespace

std::vector<double> File::read_double(const std::string& name, std::vector<hsize_t>& dims) const {
  return read_dataset<double>(*this, name, dims, H5T_FLOAT, H5T_NATIVE_DOUBLE, "floating point");
}
std::vector<std::int64_t> File::read_int(const std::string& name, std::vector<hsize_t>& dims) const {
  return read_dataset<std::int64_t>(*this, name, dims, H5T_INTEGER, H5T_NATIVE_INT64, "integer");
}

void File::attribute(const std::string& object, const std::string& name, const std::vector<double>& value) {
  const Handle o = open_object(*this, object);
  const hsize_t n = value.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a(H5Acreate2(o.get(), name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, value.data()) < 0)
    fail("cannot write attribute " + name + " of " + object);
}

void File::attribute(const std::string& object, const std::string& name, double value) {
  const Handle o = open_object(*this, object);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(o.get(), name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    fail("cannot write attribute " + name + " of " + object);
}

void File::attribute(const std::string& object, const std::string& name, const std::string& value) {
  const Handle o = open_object(*this, object);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(o.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (!a.valid() || H5Awrite(a.get(), type.get(), padded.data()) < 0)
    fail("cannot write attribute " + name + " of " + object);
}

bool File::has_attribute(const std::string& object, const std::string& name) const {
  if (object != "/" && !exists(object)) return false;
  return H5Aexists_by_name(id(), object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<double> File::read_attribute_doubles(const std::string& object, const std::string& name) const {
  if (!has_attribute(object, name)) fail("missing attribute " + name + " of " + object);
  Handle a(H5Aopen_by_name(id(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_FLOAT) fail("attribute " + name + " of " + object + " is not a number");
  Handle space(H5Aget_space(a.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (n < 0 || H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
    fail("cannot read attribute " + name + " of " + object);
  return v;
}

double File::read_attribute_double(const std::string& object, const std::string& name) const {
  const auto v = read_attribute_doubles(object, name);
  if (v.size() != 1) fail("attribute " + name + " of " + object + " is not a single number");
  return v[0];
}

std::string File::read_attribute_string(const std::string& object, const std::string& name) const {
  if (!has_attribute(object, name)) fail("missing attribute " + name + " of " + object);
  Handle a(H5Aopen_by_name(id(), object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    fail("attribute " + name + " of " + object + " is not a fixed-length string");
  std::string s(H5Tget_size(type.get()), '\0');
  if (H5Aread(a.get(), type.get(), s.data()) < 0) fail("cannot read attribute " + name + " of " + object);
  s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
  return s;
}

}  // namespace ohm::h5

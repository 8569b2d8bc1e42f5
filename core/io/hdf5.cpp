// Reading HDF5 files (hdf5.h), with the C API read-only.
#include "core/io/hdf5.h"

#include "core/error.h"
#include "core/io/hdf5_handle.h"

#include <algorithm>
#include <filesystem>
#include <type_traits>

namespace iw::h5 {

static_assert(std::is_same_v<hid_t, std::int64_t>, "ReadFile stores a hid_t as int64_t");
static_assert(sizeof(int) == 4, "the results files store int32");

namespace {

/// The innermost message of the HDF5 error stack, which is then cleared.
std::string innermost_error() {
  std::string text;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* err, void* client) -> herr_t {
        if (n == 0 && err->desc != nullptr) *static_cast<std::string*>(client) = err->desc;
        return 0;
      },
      &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? std::string("HDF5 error") : text;
}

hid_t open_file(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": results file not found");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw InputError(path + ": not an HDF5 file (damaged, or not a results file)");
  }
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0)
    throw InputError(path + ": cannot open the HDF5 file (damaged or cut short?): " +
                     innermost_error());
  return id;
}

/// A numeric dataset of `rank` dimensions (any rank when negative; its shape in `dims`), read
/// as `memory_type`.
template <class T>
std::vector<T> read(const ReadFile& f, hid_t file, const std::string& path, int rank,
                    std::vector<hsize_t>& dims, H5T_class_t type_class, hid_t memory_type) {
  f.require(path, "dataset");
  Hid set(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) f.fail(path, "cannot open the dataset: " + innermost_error());
  Hid type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != type_class)
    f.fail(path, type_class == H5T_FLOAT ? "expected floating-point values"
                                         : "expected integer values");
  Hid space(H5Dget_space(set.get()), H5Sclose);
  const int found = H5Sget_simple_extent_ndims(space.get());
  if (rank >= 0 && found != rank)
    f.fail(path, "expected " + std::to_string(rank) + " dimension(s), found " +
                     std::to_string(found));
  dims.assign(static_cast<std::size_t>(std::max(found, 0)), 0);
  if (found > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  std::vector<T> values(count);
  if (count > 0 &&
      H5Dread(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    f.fail(path, "cannot read the dataset: " + innermost_error());
  return values;
}

void check_shape(const ReadFile& f, const std::string& path, const std::vector<hsize_t>& dims,
                 Eigen::Index rows, Eigen::Index cols) {
  if ((rows >= 0 && dims[0] != static_cast<hsize_t>(rows)) ||
      (cols >= 0 && dims[1] != static_cast<hsize_t>(cols)))
    f.fail(path, "shape " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                     ", expected " + (rows >= 0 ? std::to_string(rows) : std::string("n")) +
                     " x " + std::to_string(cols));
}

/// A scalar attribute of `object`, of class `type_class`.
Hid attribute(const ReadFile& f, hid_t file, const std::string& object, const char* name,
              H5T_class_t type_class) {
  f.require(object, "object");
  const std::string where = std::string(object).append("@").append(name);
  if (H5Aexists_by_name(file, object.c_str(), name, H5P_DEFAULT) <= 0)
    f.fail(where, "attribute is missing");
  Hid a(H5Aopen_by_name(file, object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) f.fail(where, "cannot open the attribute: " + innermost_error());
  Hid type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != type_class) f.fail(where, "unexpected type");
  return a;
}

/// A variable-length UTF-8 string type for reading.
Hid utf8_string_type() {
  Hid memory(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(memory.get(), H5T_VARIABLE);
  H5Tset_cset(memory.get(), H5T_CSET_UTF8);
  return memory;
}

}  // namespace

ReadFile::ReadFile(const std::string& path) : path_(path), id_(open_file(path)) {}

ReadFile::~ReadFile() {
  if (id_ >= 0) H5Fclose(id_);
}

void ReadFile::fail(const std::string& object, const std::string& problem) const {
  throw InputError(std::string(path_).append(": ").append(object).append(": ").append(problem));
}

bool ReadFile::exists(const std::string& object) const {
  std::string prefix;
  std::size_t start = 1;
  while (start <= object.size()) {
    const std::size_t end = std::min(object.find('/', start), object.size());
    prefix.append("/").append(object, start, end - start);
    const htri_t there = H5Lexists(id_, prefix.c_str(), H5P_DEFAULT);
    if (there <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    start = end + 1;
  }
  return true;
}

void ReadFile::require(const std::string& object, const char* what) const {
  if (!exists(object))
    fail(object, std::string(what).append(" is missing (not a complete impactwall results "
                                          "file, or written by an older version)"));
}

std::vector<std::string> ReadFile::children(const std::string& group) const {
  require(group, "group");
  Hid g(H5Gopen2(id_, group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail(group, "cannot open the group: " + innermost_error());
  H5G_info_t info;
  if (H5Gget_info(g.get(), &info) < 0) fail(group, "cannot list the group: " + innermost_error());
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr,
                                            0, H5P_DEFAULT);
    if (size < 0) fail(group, "cannot list the group: " + innermost_error());
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(size));
    names.push_back(name);
  }
  return names;
}

std::size_t ReadFile::rows(const std::string& path) const {
  if (!exists(path)) return 0;
  Hid set(H5Dopen2(id_, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return 0;
  }
  Hid space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1) return 0;
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank), 0);
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return static_cast<std::size_t>(dims[0]);
}

std::vector<double> ReadFile::doubles(const std::string& path) const {
  std::vector<hsize_t> dims;
  return read<double>(*this, id_, path, 1, dims, H5T_FLOAT, H5T_NATIVE_DOUBLE);
}

std::vector<int> ReadFile::ints(const std::string& path) const {
  std::vector<hsize_t> dims;
  return read<int>(*this, id_, path, 1, dims, H5T_INTEGER, H5T_NATIVE_INT);
}

std::vector<double> ReadFile::array(const std::string& path, int rank,
                                    std::vector<std::size_t>& dims) const {
  std::vector<hsize_t> shape;
  std::vector<double> v = read<double>(*this, id_, path, rank, shape, H5T_FLOAT,
                                       H5T_NATIVE_DOUBLE);
  dims.assign(shape.begin(), shape.end());
  return v;
}

Eigen::MatrixXd ReadFile::matrix(const std::string& path, Eigen::Index rows,
                                 Eigen::Index cols) const {
  std::vector<hsize_t> dims;
  const std::vector<double> v = read<double>(*this, id_, path, 2, dims, H5T_FLOAT,
                                             H5T_NATIVE_DOUBLE);
  check_shape(*this, path, dims, rows, cols);
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
}

Eigen::MatrixXi ReadFile::int_matrix(const std::string& path, Eigen::Index cols) const {
  std::vector<hsize_t> dims;
  const std::vector<int> v = read<int>(*this, id_, path, 2, dims, H5T_INTEGER, H5T_NATIVE_INT);
  check_shape(*this, path, dims, -1, cols);
  return Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
}

std::vector<std::string> ReadFile::strings(const std::string& path, bool scalar) const {
  require(path, "dataset");
  Hid set(H5Dopen2(id_, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail(path, "cannot open the dataset: " + innermost_error());
  Hid type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0)
    fail(path, "expected variable-length strings");
  Hid space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank != (scalar ? 0 : 1))
    fail(path, scalar ? "expected a single string" : "expected a list of strings");
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  std::vector<char*> texts(static_cast<std::size_t>(std::max<hssize_t>(count, 0)), nullptr);
  const Hid memory = utf8_string_type();
  if (!texts.empty() &&
      H5Dread(set.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, texts.data()) < 0)
    fail(path, "cannot read the dataset: " + innermost_error());
  std::vector<std::string> out;
  for (char* t : texts) {
    out.emplace_back(t != nullptr ? t : "");
    H5free_memory(t);
  }
  return out;
}

bool ReadFile::has_attr(const std::string& object, const char* name) const {
  return H5Aexists_by_name(id_, object.c_str(), name, H5P_DEFAULT) > 0;
}

double ReadFile::attr_double(const std::string& object, const char* name) const {
  const Hid a = attribute(*this, id_, object, name, H5T_FLOAT);
  double v = 0.0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail(object, "cannot read " + std::string(name));
  return v;
}

int ReadFile::attr_int(const std::string& object, const char* name) const {
  const Hid a = attribute(*this, id_, object, name, H5T_INTEGER);
  int v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT, &v) < 0) fail(object, "cannot read " + std::string(name));
  return v;
}

std::string ReadFile::attr_string(const std::string& object, const char* name) const {
  const Hid a = attribute(*this, id_, object, name, H5T_STRING);
  Hid type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tis_variable_str(type.get()) <= 0) fail(object, std::string(name) + " is not a string");
  const Hid memory = utf8_string_type();
  char* text = nullptr;
  if (H5Aread(a.get(), memory.get(), &text) < 0) fail(object, "cannot read " + std::string(name));
  std::string out = text != nullptr ? text : "";
  H5free_memory(text);
  return out;
}

}  // namespace iw::h5

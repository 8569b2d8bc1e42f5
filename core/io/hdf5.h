// Reading HDF5 files: one read-only file with typed, checked reads. Each object is checked for
// existence, type and shape before it is read, so a file cut short or written by another
// program gives an InputError naming the file and the object rather than an HDF5 error stack.
// The results reader (core/results/results_reader.h) and the wizard's live view read through
// it; the results writer shares its handles (core/io/hdf5_handle.h). No HDF5 header here.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace iw::h5 {

class ReadFile {
 public:
  /// Opens `path` read-only. Throws InputError when it is missing, not HDF5 or unreadable.
  explicit ReadFile(const std::string& path);
  ~ReadFile();
  ReadFile(const ReadFile&) = delete;
  ReadFile& operator=(const ReadFile&) = delete;

  const std::string& path() const { return path_; }
  /// Throws InputError "PATH: OBJECT: PROBLEM".
  [[noreturn]] void fail(const std::string& object, const std::string& problem) const;

  /// Whether every component of `object` ("/a/b/c") exists.
  bool exists(const std::string& object) const;
  /// Throws (naming `what`: "dataset", "group"...) when `object` does not exist.
  void require(const std::string& object, const char* what) const;
  /// Names of the members of a group, in name order.
  std::vector<std::string> children(const std::string& group) const;
  /// The leading dimension of a dataset; 0 when it is missing or a scalar (a file still being
  /// written may not have it yet).
  std::size_t rows(const std::string& path) const;

  /// 1D datasets.
  std::vector<double> doubles(const std::string& path) const;
  std::vector<int> ints(const std::string& path) const;
  /// Every value of a floating-point dataset of `rank` dimensions (any rank when negative), in
  /// row-major order, and its shape in `dims`.
  std::vector<double> array(const std::string& path, int rank, std::vector<std::size_t>& dims) const;
  /// A 2D double dataset of `cols` columns (its rows checked against `rows` unless negative).
  Eigen::MatrixXd matrix(const std::string& path, Eigen::Index rows, Eigen::Index cols) const;
  Eigen::MatrixXi int_matrix(const std::string& path, Eigen::Index cols) const;
  /// Variable-length UTF-8 strings: a scalar dataset (`scalar`) or a 1D one.
  std::vector<std::string> strings(const std::string& path, bool scalar) const;

  /// Scalar attributes of `object`.
  bool has_attr(const std::string& object, const char* name) const;
  double attr_double(const std::string& object, const char* name) const;
  int attr_int(const std::string& object, const char* name) const;
  std::string attr_string(const std::string& object, const char* name) const;

 private:
  std::string path_;
  std::int64_t id_ = -1;   ///< the file's hid_t
};

}  // namespace iw::h5

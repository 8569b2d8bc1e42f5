// The byte streams of a checkpoint (format in docs/results-format.md, "Checkpoint"): each part
// of the engine writes its state into a CheckpointWriter and reads it back from a
// CheckpointReader in the same order. Doubles are stored as their 8 bytes, so a restored state
// is bitwise the one saved.
#pragma once

#include "core/error.h"

#include <Eigen/Core>

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace iw {

/// An append-only byte buffer of fixed-width little-endian values (the machine's layout; the
/// file header names the build, and a checkpoint is only read by the build that wrote it).
class CheckpointWriter {
 public:
  template <class T>
    requires std::is_arithmetic_v<T>
  void put(T value) {
    const auto* p = reinterpret_cast<const char*>(&value);
    bytes_.append(p, sizeof(T));
  }
  void put(bool value) { put<std::uint8_t>(value ? 1 : 0); }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  template <class T, class A>
    requires std::is_arithmetic_v<T>
  void put(const std::vector<T, A>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put(const Eigen::VectorXd& v) {
    put<std::uint64_t>(static_cast<std::uint64_t>(v.size()));
    if (v.size() > 0)
      bytes_.append(reinterpret_cast<const char*>(v.data()),
                    static_cast<std::size_t>(v.size()) * sizeof(double));
  }
  void put(const Eigen::Vector2d& v) {
    put(v.x());
    put(v.y());
  }
  /// A tag checked on reading, so that a reader out of step fails at once with a name.
  void tag(const char* name) { put(std::string(name)); }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }
  [[nodiscard]] std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what a CheckpointWriter wrote. Every read is bounds-checked: a short or damaged buffer
/// throws InputError naming `source` (the checkpoint file).
class CheckpointReader {
 public:
  CheckpointReader(std::string bytes, std::string source)
      : bytes_(std::move(bytes)), source_(std::move(source)) {}

  template <class T>
    requires std::is_arithmetic_v<T>
  T get() {
    T value{};
    need(sizeof(T));
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  template <class T>
    requires std::is_arithmetic_v<T>
  void get(T& value) {
    value = get<T>();
  }
  void get(bool& value) { value = get<std::uint8_t>() != 0; }
  void get(std::string& s) {
    const std::uint64_t n = count(1);
    s.assign(bytes_.data() + pos_, n);
    pos_ += n;
  }
  template <class T, class A>
    requires std::is_arithmetic_v<T>
  void get(std::vector<T, A>& v) {
    const std::uint64_t n = count(sizeof(T));
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  void get(Eigen::VectorXd& v) {
    const std::uint64_t n = count(sizeof(double));
    v.resize(static_cast<Eigen::Index>(n));
    if (n > 0) std::memcpy(v.data(), bytes_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
  }
  void get(Eigen::Vector2d& v) {
    v.x() = get<double>();
    v.y() = get<double>();
  }
  /// Reads a tag written by CheckpointWriter::tag and throws InputError when it is not `name`.
  void tag(const char* name);
  /// A size read from the buffer, checked against the bytes left (`element` bytes each).
  std::uint64_t count(std::size_t element);
  [[nodiscard]] bool at_end() const { return pos_ == bytes_.size(); }
  [[nodiscard]] const std::string& source() const { return source_; }
  [[noreturn]] void damaged(const std::string& what) const;

 private:
  void need(std::size_t n) const;
  std::string bytes_;
  std::string source_;
  std::size_t pos_ = 0;
};

}  // namespace iw

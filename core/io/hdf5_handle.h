// The HDF5 C API's handles and errors, for core's own HDF5 code only (core/io/hdf5.cpp and
// core/io/results_writer.cpp): this header includes <hdf5.h>, which never reaches a public
// header. Everything else reads HDF5 through core/io/hdf5.h.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>

namespace iw::h5 {

// Owns one HDF5 identifier. The destructor closes without checking because it only runs on the
// unwinding path after an error was already thrown; normal paths call release() and check it.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hid(Hid&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Hid& operator=(Hid&& other) noexcept {
    if (this != &other) {
      discard();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { discard(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

  /// Closes now and returns HDF5's status (0 when there was nothing to close).
  herr_t release() {
    if (id_ < 0) return 0;
    const herr_t status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  void discard() noexcept {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Gathers the HDF5 error stack (innermost first) into one line for the exception message.
struct ErrorText {
  std::string innermost;
  std::string api_function;
};

inline herr_t collect_error(unsigned n, const H5E_error2_t* err, void* client) {
  auto* text = static_cast<ErrorText*>(client);
  if (n == 0) {
    text->innermost = err->desc != nullptr ? err->desc : "";
    char minor[128] = {0};
    if (H5Eget_msg(err->min_num, nullptr, minor, sizeof minor) > 0) {
      text->innermost += std::string(" (") + minor + ")";
    }
  }
  // Walking upward, the last entry is the public API function that failed.
  if (err->func_name != nullptr) text->api_function = err->func_name;
  return 0;
}

inline std::string error_text() {
  ErrorText text;
  if (H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &text) < 0) {
    return "HDF5 error (stack unavailable)";
  }
  H5Eclear2(H5E_DEFAULT);
  if (text.innermost.empty() && text.api_function.empty()) return "HDF5 error";
  return text.api_function + ": " + text.innermost;
}

}  // namespace iw::h5

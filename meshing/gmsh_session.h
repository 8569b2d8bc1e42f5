// A scoped Gmsh API session (initialize ... finalize) and the translation of whatever Gmsh throws
// into iw::InputError. Internal to iw_meshing: only meshing/*.cpp include it.
#pragma once

#include <mutex>
#include <string>

namespace iw {

/// Holds the Gmsh API for one scope. Gmsh keeps global state and is not thread-safe, so a
/// session locks a process-wide mutex for its whole life; sessions therefore cannot nest.
/// Construction initializes Gmsh silently (General.Terminal = 0, no user config files, so a
/// user's gmshrc cannot change our meshes); destruction always finalizes, also during unwinding,
/// and restores the C locale that Gmsh's initialize changes.
class GmshSession {
 public:
  GmshSession();
  ~GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

 private:
  void restore_locale() const;

  std::unique_lock<std::mutex> lock_;
  std::string saved_locale_;
};

/// Runs `body` inside a GmshSession. InputError and std::bad_alloc pass through unchanged;
/// anything else thrown (Gmsh throws std::string, std::exception and possibly other types)
/// becomes InputError("<context>: <message>"). The session is finalized before the
/// translated error leaves, so the caller never sees a half-open Gmsh.
template <typename Body>
auto with_gmsh(const std::string& context, Body&& body) -> decltype(body());

/// Message text of the exception currently being handled (for use inside a catch block).
std::string current_gmsh_error_text();

/// Throws the InputError for the exception currently being handled (see with_gmsh).
[[noreturn]] void rethrow_as_input_error(const std::string& context);

template <typename Body>
auto with_gmsh(const std::string& context, Body&& body) -> decltype(body()) {
  try {
    GmshSession session;
    return body();
  } catch (...) {
    rethrow_as_input_error(context);
  }
}

}  // namespace iw

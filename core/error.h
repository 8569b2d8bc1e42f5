// Typed errors thrown by the libraries. The command-line front end turns each into one line of
// text and an exit code: InputError (bad scene, mesh or option: the user can fix it) exits 2,
// anything else is a program error and exits 1.
#pragma once

#include <stdexcept>
#include <string>

namespace iw {

/// Something the user gave is wrong: a scene key, a mesh file, a command-line option.
/// what() is already the full one-line message, e.g.
/// "wall.toml:12:3: bodies[0].thickness: must be > 0 (got -1, unit m)".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// A computation failed in a way the user may be able to avoid (singular stiffness, unstable
/// step, NaN). The message names the likely cause and the fix.
class SolverError : public std::runtime_error {
 public:
  explicit SolverError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace iw

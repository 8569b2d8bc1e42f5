// GmshSession and the translation of Gmsh's exceptions into iw::InputError.
#include "meshing/gmsh_session.h"

#include "core/error.h"

#include <gmsh.h>

#include <clocale>
#include <exception>
#include <new>

namespace iw {

namespace {

// One Gmsh per process: the API works on global state.
std::mutex& gmsh_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

GmshSession::GmshSession() : lock_(gmsh_mutex()) {
  // Gmsh calls setlocale(LC_ALL, "") (keeping LC_NUMERIC = "C"); put the process's locale back
  // when the session ends so that meshing has no side effect on the rest of the program.
  const char* locale = std::setlocale(LC_ALL, nullptr);
  saved_locale_ = locale != nullptr ? locale : "";
  // readConfigFiles = false: a gmshrc or gmsh-options file in the user's home must not change
  // sizes or algorithms behind our back.
  gmsh::initialize(0, nullptr, false);
  try {
    gmsh::option::setNumber("General.Terminal", 0);
  } catch (...) {
    gmsh::finalize();
    restore_locale();
    throw;
  }
}

void GmshSession::restore_locale() const {
  if (!saved_locale_.empty()) std::setlocale(LC_ALL, saved_locale_.c_str());
}

GmshSession::~GmshSession() {
  try {
    gmsh::finalize();
  } catch (...) {
    // A destructor must not throw; a failing finalize leaves nothing we could repair.
  }
  restore_locale();
}

std::string current_gmsh_error_text() {
  try {
    throw;
  } catch (const std::string& s) {
    return s;
  } catch (const char* s) {
    return s != nullptr ? std::string(s) : std::string("unknown Gmsh error");
  } catch (const std::exception& e) {
    return e.what();
  } catch (int code) {
    return "Gmsh error code " + std::to_string(code);
  } catch (...) {
    return "unknown Gmsh error";
  }
}

void rethrow_as_input_error(const std::string& context) {
  try {
    throw;
  } catch (const InputError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (...) {
    std::string text = current_gmsh_error_text();
    if (text.empty()) text = "Gmsh failed without a message";
    throw InputError(context + ": " + text);
  }
}

}  // namespace iw

// libFuzzer target for the Gmsh .msh reader: the input bytes are written to a temporary .msh
// file (mesh_body reads a path; Gmsh picks its reader by the file name) and read with
// iw::mesh_body for a geometry of type msh_file, as order 1 (T3) and then order 2 (T6).
//
// Expected outcome for bad input: iw::InputError whose message is one line that starts with the
// file's path. Anything else is a finding: a crash (also inside Gmsh), a sanitizer report, a
// hang, another exception type, a malformed message, or a mesh that check_mesh rejects.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "core/fem/mesh.h"
#include "core/scene/scene.h"
#include "meshing/wall_mesher.h"

namespace {

[[noreturn]] void finding(const char* what, const std::string& message) {
  std::fprintf(stderr, "fuzz_msh_reader: %s: %s\n", what, message.c_str());
  std::abort();
}

const std::string& temp_path() {
  static const std::string path =
      (std::filesystem::temp_directory_path() /
       std::string("iw_fuzz_msh_").append(std::to_string(::getpid())).append(".msh"))
          .string();
  return path;
}

// IW_FUZZ_VERBOSE=1 prints each outcome (for looking at single inputs, not for fuzzing).
bool verbose() {
  static const bool on = std::getenv("IW_FUZZ_VERBOSE") != nullptr;
  return on;
}

void check_message(const std::string& message, const std::string& path) {
  for (const char ch : message) {
    if (ch == '\n' || ch == '\r') finding("InputError message spans several lines", message);
  }
  if (message.rfind(path + ":", 0) != 0)
    finding("InputError message does not name the file", message);
}

void read_as(int order) {
  iw::GeometrySpec g;
  g.type = iw::GeometryType::msh_file;
  g.file = temp_path();
  try {
    const iw::FeMesh mesh = iw::mesh_body(g, order, "");
    if (verbose()) {
      std::fprintf(stderr, "order %d: %d nodes, %d elements, %zu edge sets, %zu node sets\n", order,
                   mesh.n_nodes(), mesh.n_elements(), mesh.edge_sets.size(), mesh.node_sets.size());
    }
    try {
      iw::check_mesh(mesh, "fuzz");
    } catch (const iw::InputError& e) {
      finding("mesh_body returned a mesh that check_mesh rejects", e.what());
    }
  } catch (const iw::InputError& e) {
    if (verbose()) std::fprintf(stderr, "order %d: InputError: %s\n", order, e.what());
    check_message(e.what(), temp_path());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(temp_path(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) finding("cannot write the temporary file", temp_path());
  }
  read_as(1);
  read_as(2);
  return 0;
}

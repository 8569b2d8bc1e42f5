// Checkpoints of a stopped run (format in docs/results-format.md, "Checkpoint"): the drivers
// write their whole state into a CheckpointWriter when the cancel flag stops them, and a
// resumed run reads it back from a CheckpointReader in the same order. Doubles are stored as
// their 8 bytes, so a restored state is bitwise the one saved.
#pragma once

#include "core/state_stream.h"

#include <Eigen/Core>

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace iw {

/// What a checkpoint file holds besides the state: which build and scene it belongs to, and
/// where the run stopped.
struct CheckpointHeader {
  std::string build;          ///< checkpoint_build_id() of the writer
  std::string scene_sha256;   ///< Scene::sha256 (scene text and --set overrides)
  std::string scene_path;     ///< Scene::source_path, as given (summary.json shows it)
  std::string scene_dir;      ///< absolute folder of the scene file when the run stopped: the
                              ///< base for its relative paths (a .msh file), whatever the
                              ///< working folder of the resuming process
  std::string scene_text;     ///< Scene::source_text
  std::vector<std::string> overrides;   ///< Scene::overrides, in order
  std::string kind;           ///< "fe" | "dem" | "coupled"
  double time = 0.0;          ///< [s] the state's time
};

struct ResultsPosition;
/// A results writer's position (ResultsWriter::position()) in a checkpoint; `present` false
/// when the run wrote no file.
void put_position(CheckpointWriter& out, const ResultsPosition* position);
/// Reads it back; false when the run had no file.
bool get_position(CheckpointReader& in, ResultsPosition& position);

/// The build a checkpoint is valid for: program version, compiler and build type. Bitwise
/// continuation needs the same arithmetic, so another build's checkpoint is refused.
std::string checkpoint_build_id();

/// The checkpoint's name in an output folder.
inline constexpr const char* kCheckpointFile = "checkpoint.iwck";

/// Writes header and state to `path` through `path`.tmp and a rename, so the file is either the
/// old one or the complete new one. Throws InputError when it cannot be written.
void write_checkpoint(const std::string& path, const CheckpointHeader& header,
                      const std::string& state);

/// Reads `path`: checks the magic, format version, length and checksum (InputError naming the
/// file and what is wrong: missing, not a checkpoint, another format version, truncated,
/// damaged). Returns the header and the state.
std::pair<CheckpointHeader, CheckpointReader> read_checkpoint(const std::string& path);

}  // namespace iw

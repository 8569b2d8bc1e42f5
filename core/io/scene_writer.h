// Scene -> TOML: writes a Scene as the scene file the loader reads (docs/scene-format.md), so
// that load_scene_text(write_scene_toml(s)) gives back the same Scene. Values are written in SI
// with the shortest text that reads back to the same double. No Qt here.
#pragma once

#include "core/scene/scene.h"

#include <string>
#include <vector>

namespace iw {

/// The scene as TOML text; `header` (may be empty) is written first as comment lines.
std::string write_scene_toml(const Scene& scene, const std::string& header = {});

/// A number as TOML: the shortest round-trip form, always a float ("2.0", "4e-06").
std::string toml_number(double v);
/// The same rounded to `digits` significant digits ("%.*g"), always a float: the --set values
/// the design's reruns and the ensemble's draws write, short enough to read in summary.json.
std::string toml_number(double v, int digits);
/// A string as a TOML basic string, quoted and escaped.
std::string toml_string(const std::string& s);

/// The fields in which two scenes differ, one "key.path: a != b" line each (provenance fields
/// source_path, source_text, sha256 and overrides are not compared). Empty when equal.
std::vector<std::string> scene_differences(const Scene& a, const Scene& b);

}  // namespace iw

// Reads a scene file (TOML, format in docs/scene-format.md), applies --set overrides and
// validates every key: unknown keys (with the nearest valid key suggested), wrong types, values
// out of range and missing required keys raise InputError with the message
// "FILE:LINE:COL: key.path: message (allowed ..., unit ...)".
#pragma once

#include "core/scene/scene.h"

#include <string>
#include <vector>

namespace iw {

/// Reads `path`. `overrides` are "key.path=value" strings (value in TOML syntax; a bare word is
/// taken as a string), applied before validation; array elements are addressed as
/// `bodies[0].thickness` or `bodies.0.thickness`. Relative mesh file paths are resolved against
/// the folder of `path`.
Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});

/// Same from text in memory; `name` stands for the file name in messages, `base_dir` resolves
/// relative paths.
Scene load_scene_text(const std::string& text, const std::string& name,
                      const std::vector<std::string>& overrides = {},
                      const std::string& base_dir = ".");

/// SHA-256 of `data` as 64 lowercase hex digits (used for Scene::sha256).
std::string sha256_hex(const std::string& data);

}  // namespace iw

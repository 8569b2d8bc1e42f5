// Shared fixtures of the scene loader tests: two scenes (a minimal one that leans on every
// default, a full one that sets every key) and small helpers to load text, catch messages and
// mangle a scene.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/io/scene_loader.h"

namespace scene_test {

namespace fs = std::filesystem;
using iw::InputError;
using iw::Scene;

inline iw::Scene load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return iw::load_scene_text(text, "test.toml", overrides, ".");
}

// The InputError message of loading `text`, or a test failure if it loads.
inline std::string error_of(const std::string& text,
                            const std::vector<std::string>& overrides = {}) {
  try {
    load(text, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return {};
}

// `text` with the first occurrence of `from` replaced by `to`.
inline std::string with(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scratch folder of its own for each test, under the build tree.
inline fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::path(IW_BINARY_DIR) / "scene_loader_scratch" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline constexpr const char* kMinimal = R"(
[[materials]]
name = "m"
E = 1e9
nu = 0
rho = 1000

[[bodies]]
name = "b"
material = "m"
[bodies.geometry]
type = "rectangle"
width = 1
height = 2
element_size = 0.5

[[supports]]
set = "bottom"
fix = ["x"]

[[loads]]
type = "gravity"

[[loads]]
type = "point"
set = "top"
force = [1, 2]

[[output.probes]]
name = "p"
set = "top"

[[output.sections]]
name = "s"
set = "bottom"

[analysis.modal]
)";

inline constexpr const char* kFull = R"(title = "Full scene"

[[materials]]
name = "concrete"
E = 30e9
nu = 0.2
rho = 2400

[[materials]]
name = "steel"
E = "210 GPa"
nu = 0.3
rho = "7.85 t/m3"

[[bodies]]
name = "wall"
material = "concrete"
thickness = 2.5
plane = "strain"
order = 2
mass = "lumped"
[bodies.geometry]
type = "trapezoid"
origin = [1.0, -0.5]
height = 4.0
base_width = 2
top_width = 1.0
vertical = "impact"
element_count = 400

[[bodies]]
name = "plate"
material = "steel"
[bodies.geometry]
type = "rectangle"
width = 0.5
height = "25 cm"
structured = true
element_size = "2 cm"

[[supports]]
body = "wall"
set = "bottom"
fix = ["x", "y"]

[[supports]]
body = "plate"
set = "left"
fix = ["y"]

[[loads]]
type = "point"
body = "wall"
at = [1.5, 3.0]
force = ["0 kN", "-10 kN"]
time = { type = "ramp", t0 = "1 ms", duration = "2 ms" }

[[loads]]
type = "point"
body = "plate"
set = "tip"
force = [100, 0]
time = { type = "pulse", duration = 0.004 }

[[loads]]
type = "edge_pressure"
body = "wall"
set = "impact_face"
pressure = "1.5 MPa"
time = { type = "table", times = [0, 0.001, 0.003], factors = [0, 1, 0.25] }

[[loads]]
type = "gravity"
body = "wall"
acceleration = [0.5, -9.81]
time = { type = "step", t0 = 0.002 }

[[loads]]
type = "gravity"
body = "plate"

[damping]
targets = [[2.0, 0.05], ["20 Hz", 0.02]]

[analysis.static]

[analysis.modal]
modes = 12

[analysis.transient]
duration = "50 ms"
dt = "10 us"
theta1 = 0.6
theta2 = 0.8

[output]
snapshots = [0.05, 0, 0.01, 0.01]
probe_every = 10

[[output.probes]]
name = "crest"
body = "wall"
at = [1.5, 4.0]

[[output.probes]]
name = "tip"
body = "plate"
set = "tip"

[[output.sections]]
name = "base"
body = "wall"
set = "bottom"
)";

// Mangled versions of `text`: every line dropped, every value replaced by odd ones, every
// prefix of the text. Each must load or raise InputError with one located line; anything else
// (another exception, a crash) fails. Most of them must fail.
inline void expect_only_input_errors(const std::string& text) {
  std::vector<std::string> lines;
  {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  auto joined = [&](std::size_t skip, const std::string& replacement) {
    std::string out;
    for (std::size_t i = 0; i < lines.size(); ++i)
      out += (i == skip ? replacement : lines[i]) + "\n";
    return out;
  };
  std::vector<std::string> variants;
  const char* odd[] = {"\"x\"",
                       "-1",
                       "0",
                       "1e308",
                       "-1e308",
                       "[]",
                       "{}",
                       "true",
                       "nan",
                       "inf",
                       "\"5 km\"",
                       "[[1]]",
                       "[1, \"a\"]",
                       "1979-05-27",
                       "\"\"",
                       "\"\\u0000\"",
                       "9223372036854775807",
                       "-9223372036854775808",
                       "[\"x\", \"x\", \"x\"]"};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    variants.push_back(joined(i, ""));
    const std::size_t eq = lines[i].find(" = ");
    if (eq == std::string::npos) continue;
    for (const char* v : odd) variants.push_back(joined(i, lines[i].substr(0, eq) + " = " + v));
  }
  for (std::size_t n = 0; n < text.size(); n += 7) variants.push_back(text.substr(0, n));
  std::size_t errors = 0;
  for (const std::string& v : variants) {
    try {
      load(v);
    } catch (const InputError& e) {
      ++errors;
      EXPECT_EQ(std::string(e.what()).rfind("test.toml:", 0), 0u) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not an InputError: " << e.what() << "\n--- scene:\n" << v;
    }
  }
  EXPECT_GT(errors, variants.size() / 2);
}

inline double zeta_at(const iw::DampingSpec& d, double f_hz) {
  const double w = 2.0 * std::numbers::pi * f_hz;
  return d.a0 / (2.0 * w) + d.a1 * w / 2.0;
}

}  // namespace scene_test

// Scene loader: parses the TOML text with toml++, applies the --set overrides to the parsed
// tree, then walks the tree once, section by section, converting and range-checking every value
// into a Scene. The walk never trusts a node's type: every access goes through as_*() and every
// failure becomes one InputError line "FILE:LINE:COL: key.path: message", because the user needs
// the line to fix and the rule broken. Values that came from a --set carry that --set instead of
// a file location (their nodes have no place in the file). The typed, located accessors live in
// core/io/scene_toml.h, with the --set overrides; this file holds the FE part of the format and
// SHA-256, core/io/scene_loader_dem.cpp the DEM part ([gravity], [dem]).
#include "core/io/scene_loader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/io/scene_toml.h"
#include "core/scene/accuracy_presets.h"

namespace iw {

// ------------------------------------------------------------------------ SHA-256 (FIPS 180-4)

std::string sha256_hex(const std::string& data) {
  static constexpr std::uint32_t k[64] = {
      0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
      0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
      0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
      0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
      0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
      0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
      0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
      0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
      0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
      0xc67178f2};
  std::uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                        0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  auto rotr = [](std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); };

  // Padding: the message, one 1 bit, zeros up to 56 mod 64 bytes, the bit length big-endian.
  // Copying is fine: scene texts are small.
  std::string msg = data;
  const std::uint64_t bits = static_cast<std::uint64_t>(data.size()) * 8U;
  msg.push_back(static_cast<char>(0x80));
  while (msg.size() % 64 != 56) msg.push_back('\0');
  for (int i = 7; i >= 0; --i) msg.push_back(static_cast<char>((bits >> (8 * i)) & 0xffU));

  for (std::size_t off = 0; off < msg.size(); off += 64) {
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
      w[i] = 0;
      for (int b = 0; b < 4; ++b)
        w[i] = (w[i] << 8) | static_cast<unsigned char>(msg[off + 4 * i + b]);
    }
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t t1 =
          hh + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
      const std::uint32_t t2 =
          (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      // clang-format off
      hh = g; g = f; f = e; e = d + t1; d = c; c = b; b = a; a = t1 + t2;
      // clang-format on
    }
    const std::uint32_t sums[8] = {a, b, c, d, e, f, g, hh};
    for (int i = 0; i < 8; ++i) h[i] += sums[i];
  }
  static constexpr char digits[] = "0123456789abcdef";
  std::string out;
  for (std::uint32_t v : h)
    for (int shift = 28; shift >= 0; shift -= 4) out.push_back(digits[(v >> shift) & 0xfU]);
  return out;
}

namespace {

using namespace scene_toml;

// --------------------------------------------------------------------------- scene sections

std::string body_list(const Scene& s) {
  std::vector<std::string> names;
  for (const BodySpec& b : s.bodies) names.push_back(b.name);
  return names.empty() ? "none defined" : "bodies: " + join(names);
}

// `body` of a support, load, probe or section: optional when the scene has exactly one body.
std::string body_ref(const TomlTable& t, const Scene& s) {
  if (s.bodies.empty())
    t.fail_here("refers to an FE body, but the scene has no [[bodies]] (a DEM-only scene)");
  if (!t.has("body")) {
    if (s.bodies.size() == 1) return s.bodies.front().name;
    t.missing("body", "string; required when the scene has more than one body; " + body_list(s));
  }
  const std::string name = t.str("body");
  for (const BodySpec& b : s.bodies)
    if (b.name == name) return name;
  t.fail("body", "no body named " + in_quotes(name) + " (" + body_list(s) + ")");
}

// A generated mesh beyond this is a typo in the sizing, not a model for a 2D wall.
constexpr double kMaxElements = 1e7;

void read_sizing(const TomlTable& g, GeometrySpec& geo, double area) {
  const bool size = g.has("element_size"), count = g.has("element_count");
  if (size && count) g.fail("element_count", "give either element_size or element_count, not both");
  if (!size && !count) g.fail_here("one of element_size [m] or element_count is required");
  if (size) {
    geo.element_size = g.num("element_size", kLength, positive(1e4));
    // Triangles of edge h cover about (sqrt(3)/4) h^2 each.
    const double n = area / (std::sqrt(3.0) / 4.0 * geo.element_size * geo.element_size);
    if (n > kMaxElements)
      g.fail("element_size", "gives about " + fmt4(n) + " elements (at most " + fmt(kMaxElements) +
                                 "; got " + fmt(geo.element_size) + ", unit m)");
  } else {
    geo.element_count =
        static_cast<int>(g.integer_or("element_count", 2, static_cast<long long>(kMaxElements), 0));
  }
}

GeometrySpec read_geometry(const TomlTable& g, const std::string& base_dir) {
  static const Names all = {"type",       "origin",       "width",        "height",
                            "structured", "base_width",   "top_width",    "vertical",
                            "file",       "element_size", "element_count"};
  static const Names kinds = {"rectangle", "trapezoid", "msh"};
  GeometrySpec geo;
  const std::size_t kind = g.choice("type", kinds);
  const std::string variant = "type \"" + std::string(kinds[kind]) + "\"";
  const Range coord = closed(-1e4, 1e4);
  if (kind == 0) {
    g.only({"type", "origin", "width", "height", "structured", "element_size", "element_count"},
           variant, all);
    geo.type = GeometryType::rectangle;
    geo.origin = g.vec2_or("origin", kLength, coord, Eigen::Vector2d::Zero());
    geo.width = g.num("width", kLength, positive(1e4));
    geo.height = g.num("height", kLength, positive(1e4));
    geo.structured = g.flag_or("structured", false);
    read_sizing(g, geo, geo.width * geo.height);
  } else if (kind == 1) {
    g.only({"type", "origin", "height", "base_width", "top_width", "vertical", "element_size",
            "element_count"},
           variant, all);
    geo.type = GeometryType::trapezoid;
    geo.origin = g.vec2_or("origin", kLength, coord, Eigen::Vector2d::Zero());
    geo.height = g.num("height", kLength, positive(1e4));
    geo.base_width = g.num("base_width", kLength, positive(1e4));
    geo.top_width = g.num("top_width", kLength, positive(1e4));
    if (geo.top_width > geo.base_width)
      g.fail("top_width", "must be <= base_width = " + fmt(geo.base_width) + " (got " +
                              fmt(geo.top_width) + ", unit m)");
    geo.vertical =
        static_cast<VerticalFace>(g.choice_or("vertical", {"back", "impact", "none"}, 0));
    read_sizing(g, geo, 0.5 * (geo.base_width + geo.top_width) * geo.height);
  } else {
    g.only({"type", "origin", "file"}, variant, all);
    geo.type = GeometryType::msh_file;
    geo.origin = g.vec2_or("origin", kLength, coord, Eigen::Vector2d::Zero());
    namespace fs = std::filesystem;
    fs::path p(g.str("file"));
    if (p.is_relative()) p = fs::path(base_dir) / p;
    std::error_code ec;
    if (fs::path abs = fs::absolute(p, ec); !ec) p = abs;
    p = p.lexically_normal();
    if (!fs::is_regular_file(p, ec))
      g.fail("file",
             (fs::exists(p, ec) ? "not a regular file: " : "mesh file not found: ") + p.string());
    geo.file = p.string();
  }
  return geo;
}

void read_materials_and_bodies(const TomlTable& root, const std::string& base_dir, Scene& s) {
  UniqueNames material_names, body_names;
  root.each("materials", [&](const TomlTable& m) {
    m.only({"name", "E", "nu", "rho", "damping_ratio"});
    MaterialSpec spec;
    spec.name = m.str("name");
    material_names.add(m, spec.name);
    spec.youngs_modulus = m.num("E", kPressure, positive(1e13));
    spec.poisson_ratio = m.num("nu", kRatio, half_open(0.0, 0.5));
    spec.density = m.num("rho", kDensity, positive(1e5));
    spec.damping_ratio = m.num_or("damping_ratio", kRatio, half_open(0.0, 0.5), 0.0);
    s.materials.push_back(spec);
  });
  root.each("bodies", [&](const TomlTable& b) {
    b.only({"name", "material", "thickness", "plane", "order", "mass", "geometry"});
    BodySpec spec;
    spec.name = b.str("name");
    body_names.add(b, spec.name);
    spec.material = b.str("material");
    if (std::none_of(s.materials.begin(), s.materials.end(),
                     [&](const MaterialSpec& m) { return m.name == spec.material; })) {
      std::vector<std::string> names;
      for (const MaterialSpec& m : s.materials) names.push_back(m.name);
      b.fail("material",
             "no material named " + in_quotes(spec.material) + " (" +
                 (names.empty() ? "no [[materials]] defined" : "materials: " + join(names)) + ")");
    }
    spec.thickness = b.num_or("thickness", kLength, positive(1e4), 1.0);
    spec.plane = static_cast<PlaneModel>(b.choice_or("plane", {"stress", "strain"}, 0));
    if (const toml::node* n = b.get("order"); n != nullptr) {
      const auto* i = n->as_integer();
      if (i == nullptr || (i->get() != 1 && i->get() != 2))
        b.fail("order", "must be 1 (linear T3) or 2 (quadratic T6) (got " + describe(*n) + ")");
      spec.order = static_cast<int>(i->get());
    }
    spec.mass = static_cast<MassModel>(b.choice_or("mass", {"consistent", "lumped"}, 0));
    const std::optional<TomlTable> g = b.table("geometry");
    if (!g) b.missing("geometry", "a [bodies.geometry] table with a type");
    spec.geometry = read_geometry(*g, base_dir);
    s.bodies.push_back(spec);
  });
}

void read_supports(const TomlTable& root, Scene& s) {
  root.each("supports", [&](const TomlTable& t) {
    SupportSpec sp;
    sp.frictional = t.choice_or("type", {"fixed", "frictional"}, 0) == 1;
    if (sp.frictional) {
      // A wall standing on a frictional base (core/fem/foundation.h): no fixed DOFs.
      t.only({"body", "set", "type", "mu", "subgrade_modulus", "shear_subgrade_modulus",
              "damping_ratio"});
      sp.body = body_ref(t, s);
      sp.set = t.str("set");
      sp.friction = t.num("mu", kRatio, closed(0.0, 10.0));
      sp.subgrade_modulus = t.num("subgrade_modulus", kSubgradeModulus, positive(1e15));
      sp.shear_subgrade_modulus =
          t.num_or("shear_subgrade_modulus", kSubgradeModulus, positive(1e15), 0.0);
      sp.base_damping_ratio = t.num_or("damping_ratio", kRatio, closed(0.0, 1.0), 0.05);
      for (const SupportSpec& other : s.supports)
        if (other.frictional && other.body == sp.body)
          t.fail("type", "a body stands on one frictional base (this is the second)");
      s.supports.push_back(sp);
      return;
    }
    t.only({"body", "set", "type", "fix"});
    sp.body = body_ref(t, s);
    sp.set = t.str("set");
    const toml::array* fix = t.array("fix");
    if (fix == nullptr) t.missing("fix", "[\"x\"], [\"y\"] or [\"x\", \"y\"]");
    if (fix->empty()) t.fail("fix", "must name at least one direction (allowed: \"x\", \"y\")");
    for (std::size_t i = 0; i < fix->size(); ++i) {
      const std::string p = t.sub("fix") + "[" + std::to_string(i) + "]";
      bool& flag = to_choice(t.checker(), *fix->get(i), p, {"x", "y"}) == 0 ? sp.fix_x : sp.fix_y;
      if (flag) t.checker().fail(fix->get(i), p, "direction repeated");
      flag = true;
    }
    s.supports.push_back(sp);
  });
}

TimeFunctionSpec read_time(const TomlTable& load) {
  TimeFunctionSpec tf;
  const std::optional<TomlTable> t = load.table("time");
  if (!t) return tf;
  static const Names types = {"constant", "step", "ramp", "pulse", "table"};
  static const Names all = {"type", "t0", "duration", "times", "factors"};
  const std::size_t kind = t->choice("type", types);
  tf.type = static_cast<TimeFunctionType>(kind);
  const std::string variant = "type \"" + std::string(types[kind]) + "\"";
  switch (tf.type) {
    case TimeFunctionType::constant:
      t->only({"type"}, variant, all);
      break;
    case TimeFunctionType::step:
      t->only({"type", "t0"}, variant, all);
      break;
    case TimeFunctionType::ramp:
    case TimeFunctionType::pulse:
      t->only({"type", "t0", "duration"}, variant, all);
      break;
    case TimeFunctionType::table:
      t->only({"type", "times", "factors"}, variant, all);
      break;
  }
  tf.t0 = t->num_or("t0", kTime, closed(0.0, 1e5), 0.0);
  if (tf.type == TimeFunctionType::ramp || tf.type == TimeFunctionType::pulse)
    tf.duration = t->num("duration", kTime, positive(1e5));
  if (tf.type == TimeFunctionType::table) {
    tf.times = t->num_array("times", kTime, closed(-1e5, 1e5));
    tf.factors = t->num_array("factors", kRatio, closed(-1e12, 1e12));
    if (tf.times.size() < 2)
      t->fail("times", "needs at least 2 points (got " + std::to_string(tf.times.size()) + ")");
    if (tf.factors.size() != tf.times.size())
      t->fail("factors", "must have as many entries as times (" + std::to_string(tf.times.size()) +
                             ", got " + std::to_string(tf.factors.size()) + ")");
    for (std::size_t i = 1; i < tf.times.size(); ++i)
      if (!(tf.times[i] > tf.times[i - 1]))
        t->checker().fail(t->array("times")->get(i),
                          t->sub("times") + "[" + std::to_string(i) + "]",
                          "times must be strictly increasing (got " + fmt(tf.times[i]) + " after " +
                              fmt(tf.times[i - 1]) + ", unit s)");
  }
  return tf;
}

// Exactly one of `set` and `at` locates a point load or a probe.
void read_point_location(const TomlTable& t, std::string& set, std::optional<Eigen::Vector2d>& at) {
  const bool has_set = t.has("set"), has_at = t.has("at");
  if (has_set && has_at) t.fail("at", "give either set or at, not both");
  if (!has_set && !has_at)
    t.fail_here("one of set (a node set name) or at = [x, y] [m] is required");
  if (has_set)
    set = t.str("set");
  else
    at = t.vec2("at", kLength, closed(-1e4, 1e4));
}

void read_loads(const TomlTable& root, Scene& s) {
  static const Names types = {"point", "edge_pressure", "gravity"};
  static const Names all = {"type", "body", "time",     "force",
                            "set",  "at",   "pressure", "acceleration"};
  root.each("loads", [&](const TomlTable& t) {
    LoadSpec ld;
    const std::size_t kind = t.choice("type", types);
    ld.type = static_cast<LoadType>(kind);
    const std::string variant = "type \"" + std::string(types[kind]) + "\"";
    if (ld.type == LoadType::point)
      t.only({"type", "body", "time", "force", "set", "at"}, variant, all);
    if (ld.type == LoadType::edge_pressure)
      t.only({"type", "body", "time", "set", "pressure"}, variant, all);
    if (ld.type == LoadType::gravity)
      t.only({"type", "body", "time", "acceleration"}, variant, all);
    ld.body = body_ref(t, s);
    if (ld.type == LoadType::point) {
      ld.force = t.vec2("force", kForce, closed(-1e12, 1e12));
      read_point_location(t, ld.set, ld.at);
    } else if (ld.type == LoadType::edge_pressure) {
      ld.set = t.str("set");
      ld.pressure = t.num("pressure", kPressure, closed(-1e12, 1e12));
      if (ld.pressure == 0.0) t.fail("pressure", "must be nonzero (got 0, unit Pa)");
    } else {
      ld.acceleration =
          t.vec2_or("acceleration", kAcceleration, closed(-1e5, 1e5), Eigen::Vector2d(0.0, -9.81));
    }
    ld.time = read_time(t);
    s.loads.push_back(ld);
  });
}

void read_damping(const TomlTable& root, const Scene& s, DampingSpec& d) {
  const std::optional<TomlTable> t = root.table("damping");
  if (!t) return;
  t->only({"type", "a0", "a1", "targets"});
  for (std::size_t i = 0; i < s.materials.size(); ++i)
    if (s.materials[i].damping_ratio > 0.0)
      t->fail_here("give the structural damping either here or as materials[" +
                   std::to_string(i) + "].damping_ratio, not both");
  if (s.bodies.empty())
    t->fail_here(
        "Rayleigh damping acts on FE bodies and the scene has none (discs lose energy through "
        "their restitution, friction and [dem].air_drag)");
  t->choice_or("type", {"rayleigh"}, 0);
  d.enabled = true;
  const bool coeffs = t->has("a0") || t->has("a1");
  if (coeffs && t->has("targets"))
    t->fail("targets", "give either a0 and a1, or targets, not both");
  if (coeffs) {
    d.a0 = t->num_or("a0", kRate, closed(0.0, 1e6), 0.0);
    d.a1 = t->num_or("a1", kTime, closed(0.0, 1e3), 0.0);
    return;
  }
  const toml::array* tg = t->array("targets");
  if (tg == nullptr)
    t->fail_here("give a0 [1/s] and a1 [s], or targets = [[f1, zeta1], [f2, zeta2]]");
  const Checker& c = t->checker();
  if (tg->size() != 2)
    t->fail("targets", "must hold 2 pairs [[f1_Hz, zeta1], [f2_Hz, zeta2]] (got " +
                           describe(*t->get("targets")) + ")");
  double f[2], z[2];
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string p = t->sub("targets") + "[" + std::to_string(i) + "]";
    const toml::array* pair = tg->get(i)->as_array();
    if (pair == nullptr || pair->size() != 2)
      c.fail(tg->get(i), p, "must be a pair [f_Hz, zeta] (got " + describe(*tg->get(i)) + ")");
    f[i] = to_number(c, *pair->get(0), p + "[0]", kFrequency, positive(1e9));
    z[i] = to_number(c, *pair->get(1), p + "[1]", kRatio, half_open(0.0, 1.0));
  }
  if (f[0] == f[1])
    c.fail(tg->get(1)->as_array()->get(0), t->sub("targets") + "[1][0]",
           "the two target frequencies must differ (both " + fmt(f[0]) + " Hz)");
  // zeta(w) = a0 / (2 w) + a1 w / 2 at both targets: a 2x2 linear system in (a0, a1).
  const double w1 = 2.0 * std::numbers::pi * f[0], w2 = 2.0 * std::numbers::pi * f[1];
  const double den = w2 * w2 - w1 * w1;
  double a0 = 2.0 * w1 * w2 * (z[0] * w2 - z[1] * w1) / den;
  double a1 = 2.0 * (z[1] * w2 - z[0] * w1) / den;
  // Round-off may leave a hair below zero when a target sits on the boundary; clamp that only.
  const double tol = 1e-12 * std::max(z[0], z[1]);
  if (a0 < 0.0 && a0 > -tol * std::max(w1, w2)) a0 = 0.0;
  if (a1 < 0.0 && a1 > -tol / std::min(w1, w2)) a1 = 0.0;
  if (a0 < 0.0 || a1 < 0.0)
    t->fail("targets", "give negative Rayleigh coefficients (a0 = " + fmt4(a0) + " 1/s, a1 = " +
                           fmt4(a1) + " s): zeta2/zeta1 must lie between f1/f2 and f2/f1");
  d.a0 = a0;
  d.a1 = a1;
  d.from_targets = true;
  d.f1 = f[0];
  d.zeta1 = z[0];
  d.f2 = f[1];
  d.zeta2 = z[1];
}

// A preset (core/sim/accuracy.h) sets DT as a fraction of the staggered contact limit, which is
// known only once the body is meshed (resolve_accuracy), and dem.safety now; the keys it sets
// are then not given as well, so that a scene never says two things about its step.
void read_accuracy(const TomlTable& root, Scene& s) {
  if (!root.has("accuracy")) return;
  const std::vector<std::string> names = accuracy_preset_names();
  const AccuracyPreset& preset =
      accuracy_presets()[root.choice("accuracy", Names(names.begin(), names.end()))];
  const std::string given = "accuracy = \"" + std::string(preset.name) + "\"";
  if (s.bodies.empty() || !s.dem.enabled)
    root.fail("accuracy",
              "only for a scene with both [[bodies]] and discs (a preset sets DT as a fraction of "
              "the staggered FE-DEM contact limit); an FE-only scene gives analysis.transient.dt, "
              "a DEM-only scene dem.dt or dem.safety (got " + given + ")");
  const std::string both = "not with " + given + ", which sets analysis.transient.dt = " +
                           fmt(preset.dt_factor) + " x the staggered contact limit and dem.safety = " +
                           fmt(preset.dem_safety) + ": give accuracy or the per-key values, not both";
  if (const std::optional<TomlTable> a = root.table("analysis"))
    if (const std::optional<TomlTable> tr = a->table("transient"))
      if (tr->has("dt")) tr->fail("dt", both);
  if (const std::optional<TomlTable> d = root.table("dem")) {
    if (d->has("safety")) d->fail("safety", both);
    if (!s.dem.dt_auto) d->fail("dt", both);
  }
  s.accuracy = std::string(preset.name);
  s.dem.safety = preset.dem_safety;
}

constexpr const char* kDiscsNeedTransient =
    "a scene with discs needs [analysis.transient] with its duration";

void read_analysis(const TomlTable& root, Scene& s) {
  const std::optional<TomlTable> a = root.table("analysis");
  if (!a && s.dem.enabled) root.missing("analysis", kDiscsNeedTransient);
  if (!a)
    root.missing("analysis",
                 "at least one of [analysis.static], [analysis.modal], [analysis.transient]");
  a->only({"static", "modal", "transient"});
  const bool fe = !s.bodies.empty();
  const std::string no_body =
      "needs an FE body ([[bodies]]); a DEM-only scene runs [analysis.transient] only";
  if (const std::optional<TomlTable> st = a->table("static")) {
    st->only({});
    if (!fe) st->fail_here(no_body);
    s.static_analysis.enabled = true;
  }
  if (const std::optional<TomlTable> m = a->table("modal")) {
    m->only({"modes"});
    if (!fe) m->fail_here(no_body);
    s.modal.enabled = true;
    s.modal.n_modes = static_cast<int>(m->integer_or("modes", 1, 200, 6));
  }
  if (const std::optional<TomlTable> tr = a->table("transient")) {
    tr->only({"duration", "dt", "theta1", "theta2", "initial"});
    TransientAnalysisSpec& t = s.transient;
    t.enabled = true;
    t.duration = tr->num("duration", kTime, positive(1e5));
    // dt is the FE step: required with an FE body; a DEM-only scene takes its step from [dem].dt
    // and may leave it out (0 then).
    // With an accuracy preset DT comes from the mesh (resolve_accuracy); 0 until then.
    if ((fe && s.accuracy.empty()) || tr->has("dt")) {
      t.dt = tr->num("dt", kTime, positive(10.0));
      if (t.dt > t.duration)
        tr->fail("dt",
                 "must be <= duration = " + fmt(t.duration) + " (got " + fmt(t.dt) + ", unit s)");
      // Step counts are ints downstream; beyond this the run would not end anyway.
      if (t.duration / t.dt > 1e9)
        tr->fail("dt", "gives " + fmt(std::ceil(t.duration / t.dt)) + " steps (at most 1e9; got " +
                           fmt(t.dt) + ", unit s)");
    }
    t.static_start = tr->choice_or("initial", {"rest", "static"}, 0) == 1;
    if (t.static_start && !fe)
      tr->fail("initial", "\"static\" needs an FE body (it starts the body in equilibrium under "
                          "its loads at t = 0)");
    t.theta1 = tr->num_or("theta1", kRatio, closed(0.5, 1.0), 0.5);
    // Defaulting theta2 to theta1 (0.5 when both are absent) keeps a scene that raises theta1
    // alone valid instead of failing on a value the user never wrote.
    t.theta2 = tr->num_or("theta2", kRatio, closed(0.5, 1.0), t.theta1);
    if (t.theta2 < t.theta1)
      tr->fail("theta2", "must be >= theta1 = " + fmt(t.theta1) +
                             " for unconditional stability (got " + fmt(t.theta2) + ")");
  }
  if (!s.static_analysis.enabled && !s.modal.enabled && !s.transient.enabled)
    a->fail_here(
        "at least one of [analysis.static], [analysis.modal], [analysis.transient] is required");
  if (s.dem.enabled && !s.transient.enabled) a->fail_here(kDiscsNeedTransient);
}

void read_output(const TomlTable& root, Scene& s) {
  const std::optional<TomlTable> t = root.table("output");
  if (!t) return;
  t->only({"snapshots", "probe_every", "probes", "sections", "interface_loads",
           "interface_loads_every"});
  OutputSpec& out = s.output;
  if (t->has("snapshots")) {
    if (!s.transient.enabled) t->fail("snapshots", "only allowed with an [analysis.transient]");
    const std::vector<double> times = t->num_array("snapshots", kTime, closed(0.0, 1e5));
    for (std::size_t i = 0; i < times.size(); ++i)
      if (times[i] > s.transient.duration)
        t->checker().fail(t->array("snapshots")->get(i),
                          t->sub("snapshots") + "[" + std::to_string(i) + "]",
                          "must be <= analysis.transient.duration = " + fmt(s.transient.duration) +
                              " (got " + fmt(times[i]) + ", unit s)");
    out.snapshots = times;
    std::sort(out.snapshots.begin(), out.snapshots.end());
    out.snapshots.erase(std::unique(out.snapshots.begin(), out.snapshots.end()),
                        out.snapshots.end());
  }
  out.probe_every = static_cast<int>(t->integer_or("probe_every", 1, 1000000000, 1));
  out.interface_loads = t->flag_or("interface_loads", false);
  if (out.interface_loads && !s.coupling.enabled)
    t->fail("interface_loads",
            "only for a scene with an FE body ([[bodies]]) and rocks ([[dem.discs]] or "
            "[[dem.sources]]): it records the load the rocks put on the body");
  out.interface_loads_every =
      static_cast<int>(t->integer_or("interface_loads_every", 1, 1000000000, 1));
  if (t->has("interface_loads_every") && !out.interface_loads)
    t->fail("interface_loads_every", "only with interface_loads = true");
  UniqueNames probe_names, section_names;
  t->each("probes", [&](const TomlTable& p) {
    p.only({"name", "body", "set", "at"});
    ProbeSpec spec;
    spec.name = p.str("name");
    probe_names.add(p, spec.name);
    spec.body = body_ref(p, s);
    read_point_location(p, spec.set, spec.at);
    out.probes.push_back(spec);
  });
  t->each("sections", [&](const TomlTable& p) {
    p.only({"name", "body", "set"});
    SectionSpec spec;
    spec.name = p.str("name");
    section_names.add(p, spec.name);
    spec.body = body_ref(p, s);
    spec.set = p.str("set");
    out.sections.push_back(spec);
  });
}

void read_scene(const Checker& c, const toml::table& root_table, const std::string& base_dir,
                Scene& s) {
  const TomlTable root(c, root_table, "");
  root.only({"title", "materials", "bodies", "supports", "loads", "damping", "gravity", "dem",
             "coupling", "design", "analysis", "output", "accuracy"});
  if (root.has("title")) s.title = root.str("title", false);
  read_materials_and_bodies(root, base_dir, s);
  read_dem(root, s);
  if (s.bodies.empty() && !s.dem.enabled)
    root.fail_in("bodies",
                 "at least one [[bodies]] entry is required (or, for a DEM-only scene, "
                 "[[dem.discs]] or [[dem.sources]])");
  read_accuracy(root, s);
  read_supports(root, s);
  read_loads(root, s);
  read_analysis(root, s);
  read_coupling(root, s);
  read_design(root, s);
  check_dem_against_analysis(root, s);
  read_damping(root, s, s.damping);
  read_output(root, s);
}

// toml++'s description, kept on one line, plus a hint for the commonest slip: a unit written
// after a bare number (E = 30 GPa), which TOML cannot parse.
std::string syntax_message(const toml::parse_error& e, const std::string& text) {
  std::string msg;
  for (char ch : e.description()) msg += static_cast<unsigned char>(ch) < 0x20 ? ' ' : ch;
  std::istringstream lines(text);
  std::string line;
  for (std::uint32_t n = 0; n < e.source().begin.line && std::getline(lines, line);) ++n;
  const std::size_t eq = line.find('=');
  if (eq == std::string::npos) return msg;
  std::size_t i = line.find_first_not_of(" \t", eq + 1);
  const std::size_t num = i;
  while (i < line.size() &&
         std::string_view("0123456789.eE+-_").find(line[i]) != std::string_view::npos)
    ++i;
  if (num == std::string::npos || i == num) return msg;
  i = line.find_first_not_of(" \t", i);
  if (i != std::string::npos && std::isalpha(static_cast<unsigned char>(line[i])))
    msg += " (a value with a unit must be quoted, e.g. \"30 GPa\")";
  return msg;
}

}  // namespace

// --------------------------------------------------------------------------------- entry points

Scene load_scene_text(const std::string& text, const std::string& name,
                      const std::vector<std::string>& overrides, const std::string& base_dir) {
  Checker c(name);
  if (const std::optional<TomlTextProblem> p = find_toml_text_problem(text)) {
    toml::source_region at{};
    at.begin = {p->line, p->column};
    throw InputError(c.where(nullptr, &at) + p->message);
  }
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(name));
  } catch (const toml::parse_error& e) {
    throw InputError(c.where(nullptr, &e.source()) + syntax_message(e, text));
  }
  for (const std::string& o : overrides) apply_override(root, o, c);

  Scene s;
  s.source_path = name;
  s.source_text = text;
  s.overrides = overrides;
  std::string hashed = text;
  for (const std::string& o : overrides) hashed += "\n--set " + o;
  s.sha256 = sha256_hex(hashed);
  read_scene(c, root, base_dir, s);
  return s;
}

Scene load_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": scene file not found");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a directory, not a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scene file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": error while reading the scene file");
  const fs::path dir = fs::path(path).parent_path();
  return load_scene_text(text.str(), path, overrides, dir.empty() ? "." : dir.string());
}

}  // namespace iw

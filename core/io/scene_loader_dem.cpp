// Scene loader, DEM part: the [gravity] table and the [dem] table with its rock materials,
// discs, packed sources and rigid boundaries, read into Scene::gravity and Scene::dem with the
// same typed, located accessors as the FE part (core/io/scene_toml.h). Geometry checks done here:
// a source polygon must be simple (non-adjacent edges must not touch) and have an area; a
// boundary polyline may cross itself but has no zero-length segment. Disc overlaps are the
// engine's business.
#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/scene_toml.h"
#include "core/scene/scene.h"

namespace iw::scene_toml {

namespace {

const Range kCoord = closed(-1e4, 1e4);
const Range kSpeed = closed(-1e4, 1e4);

std::string point_text(const Eigen::Vector2d& p) {
  return "[" + fmt(p.x()) + ", " + fmt(p.y()) + "]";
}

// Contact coefficients shared by rock materials and boundaries.
struct Contact {
  double e_n, e_t, mu, rolling_resistance, R_t;   // named as the keys are
};

Contact read_contact(const TomlTable& t) {
  // R_t (the rock centre's tangential restitution) or e_t (the tangential dashpot), not both.
  if (t.has("R_t") && t.has("e_t"))
    t.fail("R_t", "give R_t (the tangential restitution of the rock's centre) or e_t (the "
                  "tangential dashpot's restitution, the paper's), not both");
  return {t.num_or("e_n", kRatio, positive(1.0), 0.5), t.num_or("e_t", kRatio, positive(1.0), 0.9),
          t.num_or("mu", kRatio, closed(0.0, 10.0), 0.5),
          t.num_or("rolling_resistance", kRatio, closed(0.0, 1.0), 0.0),
          t.has("R_t") ? t.num("R_t", kRatio, closed(1.0 / 3.0, 1.0)) : 0.0};
}

// E and nu of a rock material (required) or a boundary (optional: rigid) under
// dem.stiffness = "materials"; refused otherwise, where they would do nothing.
void read_elastic(const TomlTable& t, const DemSpec& dem, bool required, double& e, double& nu) {
  if (!dem.stiffness_materials) {
    for (std::string_view key : {"E", "nu"})
      if (t.has(key))
        t.fail(key, "only used with dem.stiffness = \"materials\" (the contact stiffness from "
                    "E and nu)");
    return;
  }
  if (required || t.has("E")) e = t.num("E", kPressure, positive(1e13));
  nu = t.num_or("nu", kRatio, half_open(0.0, 0.5), 0.25);
  if (!t.has("E") && t.has("nu"))
    t.fail("nu", "given without E (a boundary without E is rigid)");
}

// `material` of a disc or source: optional when [dem] has exactly one material.
std::string rock_material_ref(const TomlTable& t, const DemSpec& dem) {
  std::vector<std::string> names;
  for (const RockMaterialSpec& m : dem.materials) names.push_back(m.name);
  if (!t.has("material")) {
    if (dem.materials.size() == 1) return dem.materials.front().name;
    t.missing("material",
              "string; required when [dem] has more than one material; materials: " + join(names));
  }
  const std::string name = t.str("material");
  if (std::find(names.begin(), names.end(), name) == names.end())
    t.fail("material", "no [[dem.materials]] entry named " + in_quotes(name) +
                           " (materials: " + join(names) + ")");
  return name;
}

// Orientation of c relative to the line a -> b: > 0 left, < 0 right, 0 on it.
double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

// Closed segments ab and cd share at least one point (crossing, touching or overlapping).
bool segments_touch(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
               o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

// A source polygon (closed implicitly) must be simple and enclose an area.
void check_polygon(const TomlTable& t, const std::vector<Eigen::Vector2d>& poly) {
  const std::size_t n = poly.size();
  auto edge = [n](std::size_t i) {
    return "edge " + std::to_string(i) + " (points " + std::to_string(i) + " to " +
           std::to_string((i + 1) % n) + ")";
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (segments_touch(poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]))
        t.fail("polygon", edge(i) + " and " + edge(j) +
                              " intersect: a source polygon must not cross or touch itself");
    }
  double twice_area = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % n];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  double extent = 0.0;
  for (const Eigen::Vector2d& p : poly) extent = std::max(extent, (p - poly[0]).norm());
  if (!(std::abs(twice_area) > 1e-12 * extent * extent))
    t.fail("polygon", "encloses no area (all points on one line or repeated)");
}

void read_grading(const TomlTable& g, RockSourceSpec& src) {
  g.only({"radius", "passing"});
  src.grading_radius = g.num_array("radius", kLength, positive(1e3));
  src.grading_passing = g.num_array("passing", kRatio, closed(0.0, 1.0));
  const std::size_t n = src.grading_radius.size();
  if (n < 2) g.fail("radius", "needs at least 2 points (got " + std::to_string(n) + ")");
  if (src.grading_passing.size() != n)
    g.fail("passing", "must have as many entries as radius (" + std::to_string(n) + ", got " +
                          std::to_string(src.grading_passing.size()) + ")");
  const Checker& c = g.checker();
  for (std::size_t i = 1; i < n; ++i) {
    if (!(src.grading_radius[i] > src.grading_radius[i - 1]))
      c.fail(g.array("radius")->get(i), g.sub("radius") + "[" + std::to_string(i) + "]",
             "radii must be strictly increasing (got " + fmt(src.grading_radius[i]) + " after " +
                 fmt(src.grading_radius[i - 1]) + ", unit m)");
    if (src.grading_passing[i] < src.grading_passing[i - 1])
      c.fail(g.array("passing")->get(i), g.sub("passing") + "[" + std::to_string(i) + "]",
             "passing fractions must not decrease (got " + fmt(src.grading_passing[i]) + " after " +
                 fmt(src.grading_passing[i - 1]) + ")");
  }
  if (src.grading_passing.back() != 1.0)
    c.fail(g.array("passing")->get(n - 1), g.sub("passing") + "[" + std::to_string(n - 1) + "]",
           "the last passing fraction must be 1 (got " + fmt(src.grading_passing.back()) +
               "): every disc is at most the largest radius");
}

void read_source(const TomlTable& t, DemSpec& dem) {
  t.only(
      {"polygon", "count", "target_fraction", "radius", "grading", "seed", "material", "velocity"});
  RockSourceSpec src;
  src.polygon = t.points("polygon", kLength, kCoord, 3);
  check_polygon(t, src.polygon);

  const bool count = t.has("count"), fraction = t.has("target_fraction");
  if (count && fraction)
    t.fail("target_fraction", "give either count or target_fraction, not both");
  if (!count && !fraction)
    t.fail_here("one of count (number of discs) or target_fraction (solid fraction) is required");
  if (count)
    src.count = static_cast<int>(t.integer_or("count", 1, 10000000, 0));
  else
    src.target_fraction = t.num("target_fraction", kRatio, positive(0.9));

  const bool radius = t.has("radius"), grading = t.has("grading");
  if (radius && grading) t.fail("grading", "give either radius or grading, not both");
  if (!radius && !grading)
    t.fail_here(
        "one of radius = [r_min, r_max] [m] or grading = { radius = [...], passing = [...] } is "
        "required");
  if (radius) {
    const toml::node* n = t.get("radius");
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 2)
      t.fail("radius",
             "must be an array [r_min, r_max] of 2 lengths [m] (got " + describe(*n) + ")");
    src.r_min = to_number(t.checker(), *a->get(0), t.sub("radius") + "[0]", kLength, positive(1e3));
    src.r_max = to_number(t.checker(), *a->get(1), t.sub("radius") + "[1]", kLength, positive(1e3));
    if (src.r_max < src.r_min)
      t.checker().fail(
          a->get(1), t.sub("radius") + "[1]",
          "r_max must be >= r_min = " + fmt(src.r_min) + " (got " + fmt(src.r_max) + ", unit m)");
  } else {
    const std::optional<TomlTable> g = t.table("grading");
    read_grading(*g, src);
  }
  src.seed = static_cast<unsigned>(t.integer_or("seed", 0, 4294967295LL, 1));
  src.material = rock_material_ref(t, dem);
  src.velocity = t.vec2_or("velocity", kVelocity, kSpeed, Eigen::Vector2d::Zero());
  dem.sources.push_back(std::move(src));
}

void read_boundary(const TomlTable& t, DemSpec& dem, UniqueNames& names) {
  t.only({"name", "points", "closed", "e_n", "e_t", "R_t", "mu", "rolling_resistance", "E", "nu"});
  BoundarySpec b;
  b.name = t.str("name");
  names.add(t, b.name);
  b.points = t.points("points", kLength, kCoord, 2);
  b.closed = t.flag_or("closed", false);
  const toml::array* a = t.array("points");
  for (std::size_t i = 1; i < b.points.size(); ++i)
    if (b.points[i] == b.points[i - 1])
      t.checker().fail(a->get(i), t.sub("points") + "[" + std::to_string(i) + "]",
                       "repeats the previous point " + point_text(b.points[i]) +
                           " (a segment needs two different points)");
  if (b.closed) {
    if (b.points.size() < 3)
      t.fail("points", "needs at least 3 points with closed = true (got " +
                           std::to_string(b.points.size()) + ")");
    if (b.points.back() == b.points.front())
      t.checker().fail(a->get(b.points.size() - 1),
                       t.sub("points") + "[" + std::to_string(b.points.size() - 1) + "]",
                       "repeats the first point; with closed = true the closing segment is "
                       "implied (drop the last point)");
  }
  const Contact k = read_contact(t);
  b.e_n = k.e_n;
  b.e_t = k.e_t;
  b.mu = k.mu;
  b.rolling_resistance = k.rolling_resistance;
  b.R_t = k.R_t;
  read_elastic(t, dem, false, b.youngs_modulus, b.poisson_ratio);
  dem.boundaries.push_back(std::move(b));
}

void read_settings(const TomlTable& d, DemSpec& dem) {
  dem.thickness = d.num_or("thickness", kLength, positive(1e4), 1.0);
  // What a disc stands for (docs/design.md, "What a 2D rock stands for").
  dem.blocks = d.choice_or("rocks", {"rows", "blocks"}, 0) == 1;
  if (dem.blocks) {
    if (d.get("effective_width") == nullptr)
      d.missing("effective_width",
                "the width of wall [m] over which one block's load is spread (for a wall, the "
                "45-degree dispersal of the load to its base section: d + 2 h; "
                "docs/scene-format.md)");
    dem.effective_width = d.num("effective_width", kLength, positive(1e4));
  } else if (d.get("effective_width") != nullptr) {
    d.fail("effective_width", "applies to rocks = \"blocks\" only (rocks are \"rows\" here)");
  }

  const toml::node* kn = d.get("stiffness");
  dem.stiffness_materials = kn && kn->as_string() && kn->as_string()->get() == "materials";
  const std::optional<double> k =
      dem.stiffness_materials
          ? std::nullopt
          : d.word_or_num("stiffness", "auto", kStiffnessPerThickness, positive(1e13));
  dem.stiffness_auto = !k.has_value() && !dem.stiffness_materials;
  dem.stiffness = k.value_or(0.0);
  if (dem.stiffness_materials && d.has("max_overlap"))
    d.fail("max_overlap", "only used with stiffness = \"auto\" (stiffness is \"materials\": "
                          "the overlap follows from E and nu)");
  if (!dem.stiffness_auto && !dem.stiffness_materials)
    for (std::string_view key : {"max_overlap", "impact_speed"})
      if (d.has(key))
        d.fail(key, "only used with stiffness = \"auto\" or \"materials\" (stiffness is given "
                    "as " + fmt(dem.stiffness) + " N/m2)");
  dem.max_overlap = d.num_or("max_overlap", kRatio, positive(0.2), 0.01);
  dem.impact_speed = d.num_or("impact_speed", kVelocity, closed(0.0, 1e4), 0.0);
  dem.tangential_stiffness_ratio =
      d.num_or("tangential_stiffness_ratio", kRatio, positive(1.0), 2.0 / 7.0);
  dem.air_drag = d.num_or("air_drag", kRate, closed(0.0, 1e6), 0.0);

  const std::optional<double> dt = d.word_or_num("dt", "auto", kTime, positive(1.0));
  dem.dt_auto = !dt.has_value();
  dem.dt = dt.value_or(0.0);
  if (!dem.dt_auto && d.has("safety"))
    d.fail("safety", "only used with dt = \"auto\" (dt is given as " + fmt(dem.dt) + " s)");
  dem.safety = d.num_or("safety", kRatio, positive(1.0), 0.2);
  dem.allow_unstable = d.flag_or("allow_unstable", false);

  if (const toml::node* n = d.get("domain")) {
    const toml::array* a = n->as_array();
    if (a == nullptr || a->size() != 4)
      d.fail("domain", "must be an array [xmin, ymin, xmax, ymax] of 4 numbers [m] (got " +
                           describe(*n) + ")");
    std::array<double, 4> box{};
    for (std::size_t i = 0; i < 4; ++i)
      box[i] = to_number(d.checker(), *a->get(i), d.sub("domain") + "[" + std::to_string(i) + "]",
                         kLength, closed(-1e5, 1e5));
    for (std::size_t i = 0; i < 2; ++i)
      if (!(box[i + 2] > box[i]))
        d.checker().fail(a->get(i + 2), d.sub("domain") + "[" + std::to_string(i + 2) + "]",
                         std::string(i == 0 ? "xmax must be > xmin" : "ymax must be > ymin") +
                             " = " + fmt(box[i]) + " (got " + fmt(box[i + 2]) + ", unit m)");
    dem.domain = box;
  }
  dem.domain_margin = d.num_or("domain_margin", kLength, positive(1e4), 5.0);
  dem.energy_tolerance = d.num_or("energy_tolerance", kRatio, positive(1.0), 0.05);

  dem.sleep = d.flag_or("sleep", false);
  if (!dem.sleep)
    for (std::string_view key : {"sleep_speed", "sleep_time", "wake_speed"})
      if (d.has(key)) d.fail(key, "only used with sleep = true");
  dem.sleep_speed = d.num_or("sleep_speed", kVelocity, positive(1e3), 0.01);
  dem.sleep_time = d.num_or("sleep_time", kTime, positive(1e3), 0.1);
  dem.wake_speed = d.num_or("wake_speed", kVelocity, positive(1e3), 2.0 * dem.sleep_speed);
  if (dem.wake_speed < dem.sleep_speed)
    d.fail("wake_speed", "must be >= sleep_speed = " + fmt(dem.sleep_speed) + " m/s (got " +
                             fmt(dem.wake_speed) + " m/s)");
}

}  // namespace

void read_dem(const TomlTable& root, Scene& s) {
  if (const std::optional<TomlTable> g = root.table("gravity")) {
    g->only({"acceleration"});
    s.gravity =
        g->vec2_or("acceleration", kAcceleration, closed(-1e5, 1e5), Eigen::Vector2d(0.0, -9.81));
  }
  const std::optional<TomlTable> d = root.table("dem");
  DemSpec& dem = s.dem;
  if (d) {
    d->only({"thickness", "stiffness", "max_overlap", "impact_speed", "tangential_stiffness_ratio",
             "air_drag", "dt", "safety", "allow_unstable", "domain", "domain_margin",
             "energy_tolerance", "sleep", "sleep_speed", "sleep_time", "wake_speed", "materials",
             "discs", "sources", "boundaries", "rocks", "effective_width"});
    read_settings(*d, dem);

    UniqueNames material_names, boundary_names;
    d->each("materials", [&](const TomlTable& m) {
      m.only({"name", "rho", "e_n", "e_t", "R_t", "mu", "rolling_resistance", "E", "nu"});
      RockMaterialSpec spec;
      spec.name = m.str("name");
      material_names.add(m, spec.name);
      spec.rho = m.num_or("rho", kDensity, positive(1e5), 2600.0);
      const Contact k = read_contact(m);
      spec.e_n = k.e_n;
      spec.e_t = k.e_t;
      spec.mu = k.mu;
      spec.rolling_resistance = k.rolling_resistance;
      spec.R_t = k.R_t;
      read_elastic(m, dem, true, spec.youngs_modulus, spec.poisson_ratio);
      dem.materials.push_back(spec);
    });
    if (dem.materials.empty()) {
      if (d->has("materials")) d->fail("materials", "at least one [[dem.materials]] is needed");
      d->fail_here("at least one [[dem.materials]] is needed");
    }
    d->each("discs", [&](const TomlTable& t) {
      t.only({"position", "velocity", "omega", "radius", "material"});
      DiscSpec disc;
      disc.position = t.vec2("position", kLength, kCoord);
      disc.velocity = t.vec2_or("velocity", kVelocity, kSpeed, Eigen::Vector2d::Zero());
      disc.angular_velocity = t.num_or("omega", kAngularVelocity, closed(-1e6, 1e6), 0.0);
      disc.radius = t.num("radius", kLength, positive(1e3));
      disc.material = rock_material_ref(t, dem);
      dem.discs.push_back(disc);
    });
    d->each("sources", [&](const TomlTable& t) { read_source(t, dem); });
    d->each("boundaries", [&](const TomlTable& t) { read_boundary(t, dem, boundary_names); });
  }
  dem.enabled = !dem.discs.empty() || !dem.sources.empty();
  if (s.gravity && !dem.enabled)
    root.fail("gravity",
              "[gravity] acts on DEM discs and the scene has none; an FE body takes gravity as a "
              "[[loads]] entry with type = \"gravity\"");
}

void read_coupling(const TomlTable& root, Scene& s) {
  const std::optional<TomlTable> c = root.table("coupling");
  CouplingSpec& cs = s.coupling;
  cs.enabled = s.dem.enabled && !s.bodies.empty();
  if (!c) return;
  if (!cs.enabled)
    root.fail("coupling", "only allowed in a scene with both [[bodies]] and discs "
                          "([[dem.discs]] or [[dem.sources]])");
  c->only({"mode", "pinballs_per_edge", "pinball_surface", "substeps", "e_n", "e_t", "R_t", "mu",
           "rolling_resistance", "critical_nodes", "interface"});
  cs.mode = c->choice_or("mode", {"pinballs", "edges"}, 0) == 0 ? CouplingMode::pinballs
                                                                 : CouplingMode::edges;
  if (cs.mode == CouplingMode::edges && c->has("pinballs_per_edge"))
    c->fail("pinballs_per_edge", "only used with mode = \"pinballs\" (mode is \"edges\")");
  cs.pinballs_per_edge = static_cast<int>(c->integer_or("pinballs_per_edge", 1, 64, 2));
  if (cs.mode == CouplingMode::edges && c->has("pinball_surface"))
    c->fail("pinball_surface", "only used with mode = \"pinballs\" (mode is \"edges\")");
  cs.pinball_spheres = c->choice_or("pinball_surface", {"polyline", "spheres"}, 0) == 1;
  if (const toml::node* n = c->get("substeps")) {
    const auto* w = n->as_string();
    if (w == nullptr || w->get() != "auto")
      cs.substeps = static_cast<int>(c->integer_or("substeps", 1, 100000, 1));
  }
  const Contact k = read_contact(*c);
  cs.e_n = k.e_n;
  cs.e_t = k.e_t;
  cs.mu = k.mu;
  cs.rolling_resistance = k.rolling_resistance;
  cs.R_t = k.R_t;
  cs.critical_nodes = static_cast<int>(c->integer_or("critical_nodes", 0, 100, 3));
  cs.interface_solve = c->choice_or("interface", {"solved", "predicted"}, 0) == 0;
}

void check_dem_against_analysis(const TomlTable& root, const Scene& s) {
  if (s.coupling.enabled && s.dem.enabled && !s.dem.dt_auto && s.coupling.substeps > 0)
    root.table("dem")->fail(
        "dt", "a scene with FE bodies and discs steps the discs at analysis.transient.dt / "
              "coupling.substeps; give dem.dt (the largest DEM step) or coupling.substeps, not "
              "both");
  if (!s.dem.enabled || s.dem.dt_auto) return;
  const TomlTable d = *root.table("dem");
  const double duration = s.transient.duration;
  if (s.dem.dt > duration)
    d.fail("dt", "must be <= analysis.transient.duration = " + fmt(duration) + " (got " +
                     fmt(s.dem.dt) + ", unit s)");
  if (duration / s.dem.dt > 1e9)
    d.fail("dt", "gives " + fmt(std::ceil(duration / s.dem.dt)) + " steps (at most 1e9; got " +
                     fmt(s.dem.dt) + ", unit s)");
}

}  // namespace iw::scene_toml

// Tests of the DEM part of the scene loader (core/io/scene_loader_dem.cpp): [gravity] and [dem]
// with rock materials, discs, sources and boundaries. A full scene parses to exact values,
// defaults, "auto" against numbers, unit strings, DEM-only scenes without FE bodies, the
// relaxed FE rules, exact error messages and the source polygon checks. The malformed DEM scenes
// are in tests/bad_inputs/ (dem_*.toml), run by test_scene_errors.cpp.
// Suites are named scene_* so that `ctest -R scene` selects them.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scene_fixtures.h"

using namespace scene_test;

namespace {

// One FE wall and every DEM key set to a value other than its default.
constexpr const char* kDemFull = R"(title = "Rockfall on a wall"

[[materials]]
name = "concrete"
E = 30e9
nu = 0.2
rho = 2400

[[bodies]]
name = "wall"
material = "concrete"
[bodies.geometry]
type = "rectangle"
width = 1
height = 3
element_size = 0.25

[[supports]]
set = "bottom"
fix = ["x", "y"]

[gravity]
acceleration = [0.5, -9.8]

[dem]
thickness = "50 cm"
stiffness = 2e9
tangential_stiffness_ratio = 0.5
air_drag = 0.1
dt = "2 us"
allow_unstable = true
domain = [-20, -1, 10, "1500 cm"]
domain_margin = 2
energy_tolerance = 0.1

[[dem.materials]]
name = "granite"
rho = "2.7 t/m3"
e_n = 0.3
e_t = 0.8
mu = 0.6
rolling_resistance = 0.05

[[dem.materials]]
name = "gravel"

[[dem.discs]]
position = [-3, 2]
velocity = [12, -1.5]
omega = -4
radius = "40 cm"
material = "granite"

[[dem.discs]]
position = ["-500 cm", 1]
radius = 0.2
material = "gravel"

[[dem.sources]]
polygon = [[-10, 5], [-6, 5], [-6, 8], [-10, 8]]
count = 250
radius = [0.1, "30 cm"]
seed = 7
material = "gravel"
velocity = [3, 0]

[[dem.sources]]
polygon = [[-15, 5], [-12, 5], [-13.5, 9]]
target_fraction = 0.6
grading = { radius = [0.05, 0.1, 0.2], passing = [0, 0.4, 1] }
seed = 0
material = "granite"

[[dem.boundaries]]
name = "slope"
points = [[-20, 10], [-5, 0], [10, 0]]
e_n = 0.4
e_t = 0.7
mu = 0.8
rolling_resistance = 0.1

[[dem.boundaries]]
name = "box"
points = [[-16, 4], [-5, 4], [-5, 10]]
closed = true

[analysis.transient]
duration = 0.5
dt = "100 us"
)";

// Discs only, leaning on every DEM default: no [[bodies]], no [[materials]], no FE dt.
constexpr const char* kDemOnly = R"(
[[dem.materials]]
name = "rock"

[[dem.discs]]
position = [0, 2]
radius = 0.5

[[dem.boundaries]]
name = "ground"
points = [[-5, 0], [5, 0]]

[analysis.transient]
duration = 2
)";

}  // namespace

// ----------------------------------------------------------------------------- valid scenes

TEST(scene_dem, full_scene_exact_values) {
  const Scene s = load(kDemFull);
  ASSERT_EQ(s.bodies.size(), 1u);
  ASSERT_TRUE(s.gravity.has_value());
  EXPECT_EQ(*s.gravity, Eigen::Vector2d(0.5, -9.8));

  const iw::DemSpec& d = s.dem;
  EXPECT_TRUE(d.enabled);
  EXPECT_DOUBLE_EQ(d.thickness, 0.5);
  EXPECT_FALSE(d.stiffness_auto);
  EXPECT_EQ(d.stiffness, 2e9);
  EXPECT_EQ(d.max_overlap, 0.01);
  EXPECT_EQ(d.impact_speed, 0.0);
  EXPECT_EQ(d.tangential_stiffness_ratio, 0.5);
  EXPECT_EQ(d.air_drag, 0.1);
  EXPECT_FALSE(d.dt_auto);
  EXPECT_DOUBLE_EQ(d.dt, 2e-6);
  EXPECT_EQ(d.safety, 0.2);
  EXPECT_TRUE(d.allow_unstable);
  ASSERT_TRUE(d.domain.has_value());
  EXPECT_EQ((*d.domain)[0], -20.0);
  EXPECT_EQ((*d.domain)[1], -1.0);
  EXPECT_EQ((*d.domain)[2], 10.0);
  EXPECT_DOUBLE_EQ((*d.domain)[3], 15.0);
  EXPECT_EQ(d.domain_margin, 2.0);
  EXPECT_EQ(d.energy_tolerance, 0.1);

  ASSERT_EQ(d.materials.size(), 2u);
  EXPECT_EQ(d.materials[0].name, "granite");
  EXPECT_DOUBLE_EQ(d.materials[0].rho, 2700.0);
  EXPECT_EQ(d.materials[0].e_n, 0.3);
  EXPECT_EQ(d.materials[0].e_t, 0.8);
  EXPECT_EQ(d.materials[0].mu, 0.6);
  EXPECT_EQ(d.materials[0].rolling_resistance, 0.05);
  EXPECT_EQ(d.materials[1].name, "gravel");

  ASSERT_EQ(d.discs.size(), 2u);
  EXPECT_EQ(d.discs[0].position, Eigen::Vector2d(-3, 2));
  EXPECT_EQ(d.discs[0].velocity, Eigen::Vector2d(12, -1.5));
  EXPECT_EQ(d.discs[0].angular_velocity, -4.0);
  EXPECT_DOUBLE_EQ(d.discs[0].radius, 0.4);
  EXPECT_EQ(d.discs[0].material, "granite");
  EXPECT_DOUBLE_EQ(d.discs[1].position.x(), -5.0);
  EXPECT_EQ(d.discs[1].velocity, Eigen::Vector2d::Zero());
  EXPECT_EQ(d.discs[1].material, "gravel");

  ASSERT_EQ(d.sources.size(), 2u);
  const iw::RockSourceSpec& a = d.sources[0];
  ASSERT_EQ(a.polygon.size(), 4u);
  EXPECT_EQ(a.polygon[0], Eigen::Vector2d(-10, 5));
  EXPECT_EQ(a.polygon[2], Eigen::Vector2d(-6, 8));
  EXPECT_EQ(a.count, 250);
  EXPECT_EQ(a.target_fraction, 0.0);
  EXPECT_EQ(a.r_min, 0.1);
  EXPECT_DOUBLE_EQ(a.r_max, 0.3);
  EXPECT_TRUE(a.grading_radius.empty());
  EXPECT_EQ(a.seed, 7u);
  EXPECT_EQ(a.material, "gravel");
  EXPECT_EQ(a.velocity, Eigen::Vector2d(3, 0));
  const iw::RockSourceSpec& b = d.sources[1];
  EXPECT_EQ(b.polygon.size(), 3u);
  EXPECT_EQ(b.count, 0);
  EXPECT_EQ(b.target_fraction, 0.6);
  EXPECT_EQ(b.r_min, 0.0);
  EXPECT_EQ(b.grading_radius, (std::vector<double>{0.05, 0.1, 0.2}));
  EXPECT_EQ(b.grading_passing, (std::vector<double>{0.0, 0.4, 1.0}));
  EXPECT_EQ(b.seed, 0u);
  EXPECT_EQ(b.material, "granite");

  ASSERT_EQ(d.boundaries.size(), 2u);
  EXPECT_EQ(d.boundaries[0].name, "slope");
  ASSERT_EQ(d.boundaries[0].points.size(), 3u);
  EXPECT_EQ(d.boundaries[0].points[1], Eigen::Vector2d(-5, 0));
  EXPECT_FALSE(d.boundaries[0].closed);
  EXPECT_EQ(d.boundaries[0].e_n, 0.4);
  EXPECT_EQ(d.boundaries[0].e_t, 0.7);
  EXPECT_EQ(d.boundaries[0].mu, 0.8);
  EXPECT_EQ(d.boundaries[0].rolling_resistance, 0.1);
  EXPECT_TRUE(d.boundaries[1].closed);

  EXPECT_TRUE(s.transient.enabled);
  EXPECT_DOUBLE_EQ(s.transient.dt, 1e-4);
}

TEST(scene_dem, defaults_when_keys_are_absent) {
  const Scene s = load(kDemOnly);
  EXPECT_TRUE(s.bodies.empty());
  EXPECT_TRUE(s.materials.empty());
  EXPECT_FALSE(s.gravity.has_value());
  const iw::DemSpec& d = s.dem;
  EXPECT_TRUE(d.enabled);
  EXPECT_EQ(d.thickness, 1.0);
  EXPECT_TRUE(d.stiffness_auto);
  EXPECT_EQ(d.stiffness, 0.0);
  EXPECT_EQ(d.max_overlap, 0.01);
  EXPECT_EQ(d.impact_speed, 0.0);
  EXPECT_EQ(d.tangential_stiffness_ratio, 2.0 / 7.0);
  EXPECT_EQ(d.air_drag, 0.0);
  EXPECT_TRUE(d.dt_auto);
  EXPECT_EQ(d.dt, 0.0);
  EXPECT_EQ(d.safety, 0.2);
  EXPECT_FALSE(d.allow_unstable);
  EXPECT_FALSE(d.domain.has_value());
  EXPECT_EQ(d.domain_margin, 5.0);
  EXPECT_EQ(d.energy_tolerance, 0.05);
  ASSERT_EQ(d.materials.size(), 1u);
  const iw::RockMaterialSpec& m = d.materials[0];
  EXPECT_EQ(m.rho, 2600.0);
  EXPECT_EQ(m.e_n, 0.5);
  EXPECT_EQ(m.e_t, 0.9);
  EXPECT_EQ(m.mu, 0.5);
  EXPECT_EQ(m.rolling_resistance, 0.0);
  ASSERT_EQ(d.discs.size(), 1u);
  EXPECT_EQ(d.discs[0].material, "rock");  // the only DEM material
  EXPECT_EQ(d.discs[0].velocity, Eigen::Vector2d::Zero());
  EXPECT_EQ(d.discs[0].angular_velocity, 0.0);
  ASSERT_EQ(d.boundaries.size(), 1u);
  const iw::BoundarySpec& g = d.boundaries[0];
  EXPECT_FALSE(g.closed);
  EXPECT_EQ(g.e_n, 0.5);
  EXPECT_EQ(g.e_t, 0.9);
  EXPECT_EQ(g.mu, 0.5);
  EXPECT_EQ(g.rolling_resistance, 0.0);
  EXPECT_TRUE(s.transient.enabled);
  EXPECT_EQ(s.transient.duration, 2.0);
  EXPECT_EQ(s.transient.dt, 0.0);  // no FE step without an FE body

  // A source takes the only material, seed 1 and zero velocity.
  const Scene src = load(with(kDemOnly, "[[dem.discs]]\nposition = [0, 2]\nradius = 0.5\n",
                              "[[dem.sources]]\npolygon = [[0, 0], [1, 0], [0, 1]]\ncount = 3\n"
                              "radius = [0.1, 0.1]\n"));
  EXPECT_TRUE(src.dem.enabled);
  EXPECT_TRUE(src.dem.discs.empty());
  ASSERT_EQ(src.dem.sources.size(), 1u);
  EXPECT_EQ(src.dem.sources[0].seed, 1u);
  EXPECT_EQ(src.dem.sources[0].material, "rock");
  EXPECT_EQ(src.dem.sources[0].velocity, Eigen::Vector2d::Zero());

  // [gravity] alone gives the standard gravity.
  const Scene gr = load(std::string(kDemOnly) + "[gravity]\n");
  ASSERT_TRUE(gr.gravity.has_value());
  EXPECT_EQ(*gr.gravity, Eigen::Vector2d(0.0, -9.81));
}

TEST(scene_dem, fe_scenes_are_unchanged_without_dem) {
  const Scene s = load(kMinimal);
  EXPECT_FALSE(s.dem.enabled);
  EXPECT_TRUE(s.dem.materials.empty());
  EXPECT_FALSE(s.gravity.has_value());
  // [dem] settings and materials without discs or sources leave DEM off.
  const Scene t = load(std::string(kMinimal) +
                       "[dem]\nthickness = 2\n[[dem.materials]]\nname = "
                       "\"r\"\n");
  EXPECT_FALSE(t.dem.enabled);
  EXPECT_EQ(t.dem.thickness, 2.0);
}

TEST(scene_dem, auto_or_number_for_stiffness_and_dt) {
  auto dem_with = [](const std::string& lines) {
    return load(with(kDemOnly, "[[dem.materials]]", "[dem]\n" + lines + "\n[[dem.materials]]")).dem;
  };
  const iw::DemSpec a = dem_with("stiffness = \"auto\"\ndt = \"auto\"");
  EXPECT_TRUE(a.stiffness_auto);
  EXPECT_TRUE(a.dt_auto);
  EXPECT_EQ(a.stiffness, 0.0);
  EXPECT_EQ(a.dt, 0.0);
  const iw::DemSpec n = dem_with("stiffness = 5e8\ndt = 1e-5");
  EXPECT_FALSE(n.stiffness_auto);
  EXPECT_EQ(n.stiffness, 5e8);
  EXPECT_FALSE(n.dt_auto);
  EXPECT_EQ(n.dt, 1e-5);
  const iw::DemSpec i = dem_with("stiffness = 100000000\ndt = 1");  // integers too
  EXPECT_EQ(i.stiffness, 1e8);
  EXPECT_EQ(i.dt, 1.0);
  const iw::DemSpec u = dem_with("stiffness = \"2 GN/m2\"\ndt = \"5 us\"");
  EXPECT_DOUBLE_EQ(u.stiffness, 2e9);
  EXPECT_DOUBLE_EQ(u.dt, 5e-6);
  // The auto settings go with auto.
  const iw::DemSpec k = dem_with(
      "stiffness = \"auto\"\nmax_overlap = 0.02\nimpact_speed = 25\ndt = \"auto\"\nsafety = 0.5");
  EXPECT_EQ(k.max_overlap, 0.02);
  EXPECT_EQ(k.impact_speed, 25.0);
  EXPECT_EQ(k.safety, 0.5);
  // --set switches between the two.
  const Scene o = load(kDemOnly, {"dem.dt=2 us", "dem.stiffness=auto"});
  EXPECT_DOUBLE_EQ(o.dem.dt, 2e-6);
  EXPECT_TRUE(o.dem.stiffness_auto);
}

TEST(scene_dem, unit_strings_convert_to_si) {
  const Scene s = load(with(with(kDemOnly, "position = [0, 2]\nradius = 0.5",
                                 "position = [\"10 cm\", \"2 m\"]\nradius = \"25 mm\"\n"
                                 "velocity = [\"36 km/h\", \"-2 m/s\"]\nomega = \"3 rad/s\""),
                            "name = \"rock\"", "name = \"rock\"\nrho = \"2.5 t/m3\""));
  const iw::DiscSpec& d = s.dem.discs[0];
  EXPECT_DOUBLE_EQ(d.position.x(), 0.1);
  EXPECT_DOUBLE_EQ(d.position.y(), 2.0);
  EXPECT_DOUBLE_EQ(d.radius, 0.025);
  EXPECT_DOUBLE_EQ(d.velocity.x(), 10.0);
  EXPECT_DOUBLE_EQ(d.velocity.y(), -2.0);
  EXPECT_EQ(d.angular_velocity, 3.0);
  EXPECT_DOUBLE_EQ(s.dem.materials[0].rho, 2500.0);
  const Scene t = load(with(kDemOnly, "[[dem.materials]]",
                            "[dem]\nthickness = \"20 cm\"\nimpact_speed = \"72 km/h\"\nair_drag = "
                            "\"0.5 1/s\"\ndomain_margin = \"150 cm\"\n[[dem.materials]]"));
  EXPECT_DOUBLE_EQ(t.dem.thickness, 0.2);
  EXPECT_DOUBLE_EQ(t.dem.impact_speed, 20.0);
  EXPECT_EQ(t.dem.air_drag, 0.5);
  EXPECT_DOUBLE_EQ(t.dem.domain_margin, 1.5);
  const Scene g = load(std::string(kDemOnly) + "[gravity]\nacceleration = [0, \"-1.62 m/s2\"]\n");
  EXPECT_DOUBLE_EQ(g.gravity->y(), -1.62);
  const std::string bad = error_of(with(kDemOnly, "radius = 0.5", "radius = \"5 km\""));
  EXPECT_NE(bad.find("dem.discs[0].radius: unknown unit \"km\" in \"5 km\" (allowed units: m, cm, "
                     "mm)"),
            std::string::npos)
      << bad;
  const std::string dims = error_of(with(kDemOnly, "radius = 0.5",
                                         "radius = 0.5\nvelocity = "
                                         "[\"1 m\", 0]"));
  EXPECT_NE(dims.find("(allowed units: m/s, km/h)"), std::string::npos) << dims;
}

TEST(scene_dem, fe_and_dem_scenes_together) {
  // A body plus discs: FE rules stay (dt required), the DEM parts are read as well.
  const Scene s = load(kDemFull);
  EXPECT_TRUE(s.dem.enabled);
  EXPECT_EQ(s.bodies.size(), 1u);
  EXPECT_NE(error_of(with(kDemFull, "dt = \"100 us\"\n", ""))
                .find("analysis.transient.dt: required key missing"),
            std::string::npos);
  // Static and modal analyses still run on the body of a mixed scene.
  const Scene m = load(std::string(kDemFull) + "[analysis.modal]\n[analysis.static]\n");
  EXPECT_TRUE(m.modal.enabled && m.static_analysis.enabled);
  // A DEM-only scene may still give an FE dt; it is checked like any other.
  EXPECT_EQ(load(with(kDemOnly, "duration = 2", "duration = 2\ndt = 0.01")).transient.dt, 0.01);
  EXPECT_NE(error_of(with(kDemOnly, "duration = 2", "duration = 2\ndt = 3")).find("must be <= "),
            std::string::npos);
  // Snapshots work in DEM-only scenes as before.
  const Scene o = load(std::string(kDemOnly) + "[output]\nsnapshots = [1, 0, 2]\n");
  EXPECT_EQ(o.output.snapshots, (std::vector<double>{0.0, 1.0, 2.0}));
}

// ---------------------------------------------------------------------------- error messages

TEST(scene_dem_errors, exact_text_and_locations) {
  // kDemOnly starts with an empty line: [[dem.materials]] is line 2, [[dem.discs]] line 5.
  EXPECT_EQ(error_of(with(kDemOnly, "radius = 0.5", "radius = -0.5")),
            "test.toml:7:10: dem.discs[0].radius: must be > 0 (got -0.5, unit m)");
  EXPECT_EQ(error_of(with(kDemOnly, "radius = 0.5", "radius = 0.5\nmaterial = \"granit\"")),
            "test.toml:8:12: dem.discs[0].material: no [[dem.materials]] entry named \"granit\" "
            "(materials: rock)");
  EXPECT_EQ(error_of(with(kDemOnly, "radius = 0.5", "radis = 0.5")),
            "test.toml:7:1: dem.discs[0].radis: unknown key (did you mean 'radius'? allowed: "
            "position, velocity, omega, radius, material)");
  EXPECT_EQ(
      error_of(with(kDemOnly, "[[dem.materials]]", "[dem]\ndt = \"fast\"\n[[dem.materials]]")),
      "test.toml:3:6: dem.dt: must be \"auto\" or a number [s] or a string \"VALUE UNIT\" "
      "(got string \"fast\"; allowed units: s, ms, us)");
  EXPECT_EQ(
      error_of(with(kDemOnly, "[[dem.materials]]", "[dem]\nstiffness = true\n[[dem.materials]]")),
      "test.toml:3:13: dem.stiffness: must be \"auto\" or a number [N/m2] or a string "
      "\"VALUE UNIT\" (got boolean true; allowed units: N/m2, kN/m2, MN/m2, GN/m2)");
  // Without [[dem.materials]] the error points at the [dem] table (here implicit: it starts at
  // the first [[dem.discs]] header).
  EXPECT_EQ(error_of(with(kDemOnly, "[[dem.materials]]\nname = \"rock\"\n", "")),
            "test.toml:3:1: dem: at least one [[dem.materials]] is needed");
  EXPECT_EQ(error_of(with(kDemOnly, "[[dem.materials]]\nname = \"rock\"\n", "[dem]\n")),
            "test.toml:2:1: dem: at least one [[dem.materials]] is needed");
  // Two materials: a disc must say which.
  const std::string two = error_of(
      with(kDemOnly, "name = \"rock\"", "name = \"rock\"\n[[dem.materials]]\nname = \"ice\""));
  EXPECT_NE(two.find("dem.discs[0].material: required key missing (string; required when [dem] "
                     "has more than one material; materials: rock, ice)"),
            std::string::npos)
      << two;
}

TEST(scene_dem_errors, scene_level_rules) {
  // Neither a body nor discs.
  const std::string none = error_of("[analysis.transient]\nduration = 1\n");
  EXPECT_NE(none.find("bodies: at least one [[bodies]] entry is required (or, for a DEM-only "
                      "scene, [[dem.discs]] or [[dem.sources]])"),
            std::string::npos)
      << none;
  // Boundaries alone are no DEM scene.
  const std::string walls_only = error_of(with(kDemOnly,
                                               "[[dem.discs]]\nposition = [0, 2]\n"
                                               "radius = 0.5\n",
                                               ""));
  EXPECT_NE(walls_only.find("at least one [[bodies]] entry is required"), std::string::npos);
  // A DEM scene without its transient analysis.
  const std::string no_tr =
      error_of(with(kDemOnly, "[analysis.transient]\nduration = 2", "[analysis.modal]"));
  EXPECT_NE(no_tr.find("analysis.modal: needs an FE body"), std::string::npos) << no_tr;
  EXPECT_EQ(error_of(with(kDemOnly, "[analysis.transient]\nduration = 2\n", "")),
            "test.toml:1:1: analysis: required key missing (a scene with discs needs "
            "[analysis.transient] with its duration)");
  const std::string mixed_no_tr = error_of(
      with(kDemFull, "[analysis.transient]\nduration = 0.5\ndt = \"100 us\"", "[analysis.static]"));
  EXPECT_NE(
      mixed_no_tr.find("analysis: a scene with discs needs [analysis.transient] with its duration"),
      std::string::npos)
      << mixed_no_tr;
  EXPECT_NE(error_of(std::string(kDemOnly) + "[analysis.static]\n")
                .find("analysis.static: needs an FE body"),
            std::string::npos);
  // FE-only parts of a DEM-only scene.
  EXPECT_NE(error_of(std::string(kDemOnly) + "[[supports]]\nset = \"bottom\"\nfix = [\"x\"]\n")
                .find("supports[0]: refers to an FE body, but the scene has no [[bodies]]"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kDemOnly) + "[damping]\na0 = 1\n")
                .find("damping: Rayleigh damping acts on FE bodies"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "[gravity]\n")
                .find("gravity: [gravity] acts on DEM discs and the scene has none"),
            std::string::npos);
  // A given DEM step longer than the run.
  EXPECT_NE(error_of(with(kDemOnly, "[[dem.materials]]", "[dem]\ndt = 1\n[[dem.materials]]"),
                     {"analysis.transient.duration=0.5"})
                .find("dem.dt: must be <= analysis.transient.duration = 0.5 (got 1, unit s)"),
            std::string::npos);
  EXPECT_NE(error_of(with(kDemOnly, "[[dem.materials]]", "[dem]\ndt = 1e-12\n[[dem.materials]]"),
                     {"analysis.transient.duration=1e4"})
                .find("dem.dt: gives 1e16 steps (at most 1e9"),
            std::string::npos);
}

TEST(scene_dem_errors, auto_only_settings_with_given_values) {
  const std::string k = error_of(with(kDemOnly, "[[dem.materials]]",
                                      "[dem]\nstiffness = 1e9\nmax_overlap = 0.02\n"
                                      "[[dem.materials]]"));
  EXPECT_NE(k.find("dem.max_overlap: only used with stiffness = \"auto\" or \"materials\" "
                   "(stiffness is given as 1e9 N/m2)"),
            std::string::npos)
      << k;
  const std::string d = error_of(
      with(kDemOnly, "[[dem.materials]]", "[dem]\ndt = 1e-5\nsafety = 0.3\n[[dem.materials]]"));
  EXPECT_NE(d.find("dem.safety: only used with dt = \"auto\" (dt is given as 1e-5 s)"),
            std::string::npos)
      << d;
}

TEST(scene_dem_errors, ranges) {
  auto dem_error = [](const std::string& lines) {
    return error_of(with(kDemOnly, "[[dem.materials]]", "[dem]\n" + lines + "\n[[dem.materials]]"));
  };
  const std::pair<std::string, std::string> cases[] = {
      {"thickness = 0", "dem.thickness: must be > 0"},
      {"stiffness = 0", "dem.stiffness: must be > 0"},
      {"stiffness = 1e14", "dem.stiffness: must be <= 1e13"},
      {"max_overlap = 0.3", "dem.max_overlap: must be <= 0.2"},
      {"impact_speed = -1", "dem.impact_speed: must be >= 0"},
      {"tangential_stiffness_ratio = 1.5", "dem.tangential_stiffness_ratio: must be <= 1"},
      {"air_drag = -0.1", "dem.air_drag: must be >= 0"},
      {"dt = 2", "dem.dt: must be <= 1"},
      {"dt = \"auto \"", "dem.dt: must be \"auto\" or a number"},
      {"safety = 0", "dem.safety: must be > 0"},
      {"allow_unstable = 1", "dem.allow_unstable: must be true or false"},
      {"domain = [0, 0, 1]", "dem.domain: must be an array [xmin, ymin, xmax, ymax]"},
      {"domain = [0, 0, 0, 1]", "dem.domain[2]: xmax must be > xmin = 0 (got 0, unit m)"},
      {"domain = [0, 2, 1, 1]", "dem.domain[3]: ymax must be > ymin = 2 (got 1, unit m)"},
      {"domain_margin = 0", "dem.domain_margin: must be > 0"},
      {"energy_tolerance = 1.5", "dem.energy_tolerance: must be <= 1"},
  };
  for (const auto& [lines, fragment] : cases) {
    const std::string msg = dem_error(lines);
    EXPECT_NE(msg.find(fragment), std::string::npos) << lines << "\ngot: " << msg;
  }
  auto material_error = [](const std::string& line) {
    return error_of(with(kDemOnly, "name = \"rock\"", "name = \"rock\"\n" + line));
  };
  const std::pair<std::string, std::string> materials[] = {
      {"rho = 0", "dem.materials[0].rho: must be > 0"},
      {"e_n = 0", "dem.materials[0].e_n: must be > 0"},
      {"e_n = 1.01", "dem.materials[0].e_n: must be <= 1"},
      {"e_t = 0", "dem.materials[0].e_t: must be > 0"},
      {"mu = -0.1", "dem.materials[0].mu: must be >= 0"},
      {"mu = 11", "dem.materials[0].mu: must be <= 10"},
      {"rolling_resistance = 2", "dem.materials[0].rolling_resistance: must be <= 1"},
      {"E = 1e9", "dem.materials[0].E: only used with dem.stiffness = \"materials\""},
      {"R_t = 0.3", "dem.materials[0].R_t: must be >= 0.333"},
      {"R_t = 1.1", "dem.materials[0].R_t: must be <= 1"},
      {"R_t = 0.8\ne_t = 0.9", "dem.materials[0].R_t: give R_t (the tangential restitution of "
                                "the rock's centre) or e_t"},
  };
  for (const auto& [line, fragment] : materials) {
    const std::string msg = material_error(line);
    EXPECT_NE(msg.find(fragment), std::string::npos) << line << "\ngot: " << msg;
  }
}

// -------------------------------------------------------------------------------- geometry

namespace {

std::string source_scene(const std::string& polygon) {
  return with(kDemOnly, "[[dem.discs]]\nposition = [0, 2]\nradius = 0.5\n",
              "[[dem.sources]]\npolygon = " + polygon + "\ncount = 10\nradius = [0.1, 0.2]\n");
}

}  // namespace

TEST(scene_dem, stiffness_from_the_materials_needs_each_rock_s_e) {
  const std::string rule = "[dem]\nstiffness = \"materials\"\n[[dem.materials]]";
  const std::string missing = error_of(with(kDemOnly, "[[dem.materials]]", rule));
  EXPECT_NE(missing.find("dem.materials[0].E"), std::string::npos) << missing;
  const Scene s = iw::load_scene_text(
      with(with(kDemOnly, "[[dem.materials]]", rule), "name = \"rock\"",
           "name = \"rock\"\nE = 50e9\nnu = 0.3"),
      "t.toml");
  EXPECT_TRUE(s.dem.stiffness_materials);
  EXPECT_FALSE(s.dem.stiffness_auto);
  EXPECT_DOUBLE_EQ(s.dem.materials[0].youngs_modulus, 50e9);
  EXPECT_DOUBLE_EQ(s.dem.materials[0].poisson_ratio, 0.3);
  const std::string overlap = error_of(with(with(kDemOnly, "[[dem.materials]]",
                                                 "[dem]\nstiffness = \"materials\"\nmax_overlap = "
                                                 "0.01\n[[dem.materials]]"),
                                            "name = \"rock\"", "name = \"rock\"\nE = 50e9"));
  EXPECT_NE(overlap.find("dem.max_overlap: only used with stiffness = \"auto\""),
            std::string::npos)
      << overlap;
}

TEST(scene_dem, tangential_restitution_is_read_where_given) {
  const Scene s = iw::load_scene_text(
      with(kDemOnly, "name = \"rock\"", "name = \"rock\"\nR_t = 0.8"), "t.toml");
  EXPECT_DOUBLE_EQ(s.dem.materials[0].R_t, 0.8);
  const Scene d = iw::load_scene_text(kDemOnly, "t.toml");
  EXPECT_EQ(d.dem.materials[0].R_t, 0.0);   // not given: e_t's dashpot
}

TEST(scene_dem_geometry, simple_polygons_load) {
  const char* ok[] = {
      "[[0, 0], [1, 0], [0, 1]]",                          // triangle
      "[[0, 0], [0, 1], [1, 1], [1, 0]]",                  // clockwise square
      "[[0, 0], [4, 0], [4, 4], [2, 1], [0, 4]]",          // concave
      "[[0, 0], [2, 0], [2, 2], [1, 2], [1, 1], [0, 1]]",  // L shape
      "[[0, 0], [1, 0], [2, 0], [2, 1]]",                  // collinear consecutive points
  };
  for (const char* p : ok)
    EXPECT_EQ(load(source_scene(p)).dem.sources.at(0).polygon.size() > 2, true) << p;
}

TEST(scene_dem_geometry, self_intersecting_polygons_fail) {
  const std::pair<std::string, std::string> bad[] = {
      {"[[0, 0], [1, 1], [1, 0], [0, 1]]",
       "dem.sources[0].polygon: edge 0 (points 0 to 1) and edge 2 (points 2 to 3) intersect"},
      // A vertex touching a non-adjacent edge.
      {"[[0, 0], [4, 0], [4, 4], [2, 0], [0, 4]]",
       "edge 0 (points 0 to 1) and edge 2 (points 2 to 3) intersect"},
      // A repeated point makes two non-adjacent edges meet.
      {"[[0, 0], [1, 0], [1, 0], [1, 1]]", "intersect"},
      // A spike that doubles back along itself.
      {"[[0, 0], [2, 0], [2, 2], [2, 3], [2, 1], [0, 2]]", "intersect"},
      {"[[0, 0], [1, 1], [2, 2]]", "dem.sources[0].polygon: encloses no area"},
      {"[[0, 0], [1, 0], [1, 0]]", "encloses no area"},
      {"[[0, 0], [1, 0]]", "dem.sources[0].polygon: needs at least 3 points [x, y] (got 2)"},
  };
  for (const auto& [polygon, fragment] : bad) {
    const std::string msg = error_of(source_scene(polygon));
    EXPECT_NE(msg.find(fragment), std::string::npos) << polygon << "\ngot: " << msg;
  }
}

TEST(scene_dem_geometry, boundaries) {
  auto boundary = [](const std::string& lines) {
    return with(kDemOnly, "points = [[-5, 0], [5, 0]]", lines);
  };
  // Crossing itself is allowed for a polyline; a closed one closes implicitly.
  EXPECT_EQ(
      load(boundary("points = [[0, 0], [2, 2], [2, 0], [0, 2]]")).dem.boundaries[0].points.size(),
      4u);
  EXPECT_TRUE(
      load(boundary("points = [[0, 0], [2, 0], [1, 1]]\nclosed = true")).dem.boundaries[0].closed);
  const std::pair<std::string, std::string> bad[] = {
      {"points = [[0, 0]]", "dem.boundaries[0].points: needs at least 2 points [x, y] (got 1)"},
      {"points = [[0, 0], [1, 0], [1, 0]]",
       "dem.boundaries[0].points[2]: repeats the previous point [1, 0]"},
      {"points = [[0, 0], [1, 0]]\nclosed = true",
       "dem.boundaries[0].points: needs at least 3 points with closed = true (got 2)"},
      {"points = [[0, 0], [1, 0], [1, 1], [0, 0]]\nclosed = true",
       "dem.boundaries[0].points[3]: repeats the first point"},
      {"points = [0, 0]", "dem.boundaries[0].points[0]: must be an array [x, y] of 2 numbers"},
      {"points = [[0, 0], [1, 0]]\nmu = -1", "dem.boundaries[0].mu: must be >= 0"},
  };
  for (const auto& [lines, fragment] : bad) {
    const std::string msg = error_of(boundary(lines));
    EXPECT_NE(msg.find(fragment), std::string::npos) << lines << "\ngot: " << msg;
  }
}

// ---------------------------------------------------------------------------------- sources

TEST(scene_dem_sources, count_fraction_radius_grading_rules) {
  auto src = [](const std::string& body) {
    return with(kDemOnly, "[[dem.discs]]\nposition = [0, 2]\nradius = 0.5\n",
                "[[dem.sources]]\npolygon = [[0, 0], [1, 0], [0, 1]]\n" + body + "\n");
  };
  const std::pair<std::string, std::string> bad[] = {
      {"count = 3\ntarget_fraction = 0.5\nradius = [0.1, 0.2]",
       "dem.sources[0].target_fraction: give either count or target_fraction, not both"},
      {"radius = [0.1, 0.2]", "dem.sources[0]: one of count (number of discs) or target_fraction"},
      {"count = 0\nradius = [0.1, 0.2]", "dem.sources[0].count: must be >= 1 (got 0)"},
      {"count = 2.0\nradius = [0.1, 0.2]", "dem.sources[0].count: must be an integer"},
      {"count = 10000001\nradius = [0.1, 0.2]", "must be <= 10000000"},
      {"target_fraction = 0.95\nradius = [0.1, 0.2]", "must be <= 0.9"},
      {"count = 3", "dem.sources[0]: one of radius = [r_min, r_max] [m] or grading"},
      {"count = 3\nradius = [0.2, 0.1]",
       "dem.sources[0].radius[1]: r_max must be >= r_min = 0.2 (got 0.1, unit m)"},
      {"count = 3\nradius = [0, 0.1]", "dem.sources[0].radius[0]: must be > 0"},
      {"count = 3\nradius = 0.1", "dem.sources[0].radius: must be an array [r_min, r_max]"},
      {"count = 3\nradius = [0.1, 0.2]\ngrading = { radius = [0.1, 0.2], passing = [0, 1] }",
       "dem.sources[0].grading: give either radius or grading, not both"},
      {"count = 3\ngrading = { radius = [0.1, 0.2], passing = [0, 0.9] }",
       "dem.sources[0].grading.passing[1]: the last passing fraction must be 1 (got 0.9)"},
      {"count = 3\ngrading = { radius = [0.1], passing = [1] }",
       "dem.sources[0].grading.radius: needs at least 2 points (got 1)"},
      {"count = 3\ngrading = { radius = [0.1, 0.2], passing = [1] }",
       "dem.sources[0].grading.passing: must have as many entries as radius (2, got 1)"},
      {"count = 3\ngrading = { radius = [0.2, 0.1], passing = [0, 1] }",
       "dem.sources[0].grading.radius[1]: radii must be strictly increasing"},
      {"count = 3\ngrading = { radius = [0.1, 0.2, 0.3], passing = [0, 0.6, 0.5] }",
       "dem.sources[0].grading.passing[2]: passing fractions must not decrease"},
      {"count = 3\ngrading = { radius = [0.1, 0.2], passing = [-0.1, 1] }",
       "dem.sources[0].grading.passing[0]: must be >= 0"},
      {"count = 3\ngrading = { radii = [0.1, 0.2], passing = [0, 1] }",
       "dem.sources[0].grading.radii: unknown key (did you mean 'radius'?"},
      {"count = 3\nradius = [0.1, 0.2]\nseed = -1", "dem.sources[0].seed: must be >= 0"},
      {"count = 3\nradius = [0.1, 0.2]\nseed = 4294967296", "must be <= 4294967295"},
  };
  for (const auto& [body, fragment] : bad) {
    const std::string msg = error_of(src(body));
    EXPECT_NE(msg.find(fragment), std::string::npos) << body << "\ngot: " << msg;
  }
  const Scene g =
      load(src("count = 3\nseed = 4294967295\n[dem.sources.grading]\nradius = [0.1, "
               "\"20 cm\"]\npassing = [0.25, 1]"));
  EXPECT_EQ(g.dem.sources[0].seed, 4294967295u);
  EXPECT_DOUBLE_EQ(g.dem.sources[0].grading_radius[1], 0.2);
  EXPECT_EQ(g.dem.sources[0].grading_passing[0], 0.25);
}

TEST(scene_dem, duplicate_names) {
  const std::string m = error_of(
      with(kDemOnly, "name = \"rock\"", "name = \"rock\"\n[[dem.materials]]\nname = \"rock\""));
  EXPECT_NE(m.find("dem.materials[1].name: duplicate name \"rock\" (first used at "
                   "dem.materials[0].name)"),
            std::string::npos)
      << m;
  const std::string b = error_of(
      std::string(kDemOnly) + "[[dem.boundaries]]\nname = \"ground\"\npoints = [[0, 0], [1, 1]]\n");
  EXPECT_NE(b.find("dem.boundaries[1].name: duplicate name \"ground\""), std::string::npos) << b;
  // Rock materials and FE materials are separate name spaces (and FE materials may stand in a
  // scene without FE bodies).
  const Scene s =
      load(std::string(kDemOnly) + "[[materials]]\nname = \"rock\"\nE = 1e9\nnu = 0\nrho = 1000\n");
  EXPECT_EQ(s.materials.at(0).name, "rock");
  EXPECT_EQ(s.dem.materials.at(0).name, "rock");
}

TEST(scene_dem, mangled_input_raises_only_input_error) {
  expect_only_input_errors(kDemFull);
  expect_only_input_errors(kDemOnly);
}

// ----------------------------------------------------------------------- the documentation

TEST(scene_dem, documented_dem_example_loads) {
  const std::string doc = read_text(fs::path(IW_SOURCE_DIR) / "docs" / "scene-format.md");
  const std::size_t head = doc.find("## Complete DEM example");
  ASSERT_NE(head, std::string::npos);
  const std::size_t begin = doc.find("```toml\n", head);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```\n", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const Scene s = iw::load_scene_text(doc.substr(begin + 8, end - begin - 8), "scene-format.md");
  EXPECT_TRUE(s.dem.enabled);
  EXPECT_TRUE(s.gravity.has_value());
  EXPECT_FALSE(s.dem.boundaries.empty());
  EXPECT_FALSE(s.dem.sources.empty());
  EXPECT_FALSE(s.dem.discs.empty());
}

// Tests of the scene loader (core/io/scene_loader) on valid scenes: a full scene parses into
// exact values, defaults and every enum, unit strings, Rayleigh targets, file handling, SHA-256,
// and the complete example of docs/scene-format.md. Error paths are in test_scene_errors.cpp.
// Suites are named scene_* so that `ctest -R scene` selects them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "scene_fixtures.h"

using namespace scene_test;

// ------------------------------------------------------------------------------------ SHA-256

TEST(scene_sha256, known_vectors) {
  EXPECT_EQ(iw::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(iw::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(iw::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(iw::sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(scene_sha256, padding_boundaries) {
  // Lengths around the 56- and 64-byte block edges, where padding spills into a second block.
  const std::pair<int, const char*> cases[] = {
      {55, "d5e285683cd4efc02d021a5c62014694958901005d6f71e89e0989fac77e4072"},
      {56, "04c26261370ee7541549d16dee320c723e3fd14671e66a099afe0a377c16888e"},
      {63, "75220b47218278e656f2013bb8f0c455a25eaf01e86c64924e9d48d89776d6f2"},
      {64, "7ce100971f64e7001e8fe5a51973ecdfe1ced42befe7ee8d5fd6219506b5393c"},
      {65, "9537c5fdf120482f7d58d25e9ed583f52c02b4e304ea814db1633ad565aed7e9"},
      {119, "000b48d4edf0fa7bee3c6236ecd2785baa5db4eeb8bb54341b029e0d9fa5fb0c"},
      {120, "13f05a0b594787f5ecd315edc96141bd3243203d1b7d4f0836f37308b276ba98"},
  };
  for (const auto& [n, hex] : cases) EXPECT_EQ(iw::sha256_hex(std::string(n, 'x')), hex) << n;
}

// ------------------------------------------------------------------------------ valid scenes

TEST(scene_loader, full_scene_exact_values) {
  const Scene s = load(kFull);
  EXPECT_EQ(s.source_path, "test.toml");
  EXPECT_EQ(s.source_text, kFull);
  EXPECT_EQ(s.sha256, iw::sha256_hex(kFull));
  EXPECT_TRUE(s.overrides.empty());
  EXPECT_EQ(s.title, "Full scene");

  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "concrete");
  EXPECT_EQ(s.materials[0].youngs_modulus, 30e9);
  EXPECT_EQ(s.materials[0].poisson_ratio, 0.2);
  EXPECT_EQ(s.materials[0].density, 2400.0);
  EXPECT_EQ(s.materials[1].name, "steel");
  EXPECT_DOUBLE_EQ(s.materials[1].youngs_modulus, 210e9);
  EXPECT_DOUBLE_EQ(s.materials[1].density, 7850.0);
  EXPECT_EQ(&s.material("steel"), &s.materials[1]);
  EXPECT_THROW(s.material("wood"), InputError);

  ASSERT_EQ(s.bodies.size(), 2u);
  const iw::BodySpec& wall = s.bodies[0];
  EXPECT_EQ(wall.name, "wall");
  EXPECT_EQ(wall.material, "concrete");
  EXPECT_EQ(wall.thickness, 2.5);
  EXPECT_EQ(wall.plane, iw::PlaneModel::strain);
  EXPECT_EQ(wall.order, 2);
  EXPECT_EQ(wall.mass, iw::MassModel::lumped);
  EXPECT_EQ(wall.geometry.type, iw::GeometryType::trapezoid);
  EXPECT_EQ(wall.geometry.origin, Eigen::Vector2d(1.0, -0.5));
  EXPECT_EQ(wall.geometry.height, 4.0);
  EXPECT_EQ(wall.geometry.base_width, 2.0);
  EXPECT_EQ(wall.geometry.top_width, 1.0);
  EXPECT_EQ(wall.geometry.vertical, iw::VerticalFace::impact);
  EXPECT_EQ(wall.geometry.element_count, 400);
  EXPECT_EQ(wall.geometry.element_size, 0.0);
  const iw::BodySpec& plate = s.bodies[1];
  EXPECT_EQ(plate.thickness, 1.0);
  EXPECT_EQ(plate.plane, iw::PlaneModel::stress);
  EXPECT_EQ(plate.order, 1);
  EXPECT_EQ(plate.mass, iw::MassModel::consistent);
  EXPECT_EQ(plate.geometry.type, iw::GeometryType::rectangle);
  EXPECT_EQ(plate.geometry.origin, Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(plate.geometry.width, 0.5);
  EXPECT_DOUBLE_EQ(plate.geometry.height, 0.25);
  EXPECT_TRUE(plate.geometry.structured);
  EXPECT_DOUBLE_EQ(plate.geometry.element_size, 0.02);
  EXPECT_EQ(plate.geometry.element_count, 0);

  ASSERT_EQ(s.supports.size(), 2u);
  EXPECT_EQ(s.supports[0].body, "wall");
  EXPECT_EQ(s.supports[0].set, "bottom");
  EXPECT_TRUE(s.supports[0].fix_x && s.supports[0].fix_y);
  EXPECT_EQ(s.supports[1].body, "plate");
  EXPECT_FALSE(s.supports[1].fix_x);
  EXPECT_TRUE(s.supports[1].fix_y);

  ASSERT_EQ(s.loads.size(), 5u);
  const iw::LoadSpec& p0 = s.loads[0];
  EXPECT_EQ(p0.type, iw::LoadType::point);
  EXPECT_EQ(p0.body, "wall");
  ASSERT_TRUE(p0.at.has_value());
  EXPECT_EQ(*p0.at, Eigen::Vector2d(1.5, 3.0));
  EXPECT_TRUE(p0.set.empty());
  EXPECT_EQ(p0.force, Eigen::Vector2d(0.0, -10e3));
  EXPECT_EQ(p0.time.type, iw::TimeFunctionType::ramp);
  EXPECT_DOUBLE_EQ(p0.time.t0, 1e-3);
  EXPECT_DOUBLE_EQ(p0.time.duration, 2e-3);
  const iw::LoadSpec& p1 = s.loads[1];
  EXPECT_EQ(p1.set, "tip");
  EXPECT_FALSE(p1.at.has_value());
  EXPECT_EQ(p1.force, Eigen::Vector2d(100.0, 0.0));
  EXPECT_EQ(p1.time.type, iw::TimeFunctionType::pulse);
  EXPECT_EQ(p1.time.t0, 0.0);
  EXPECT_EQ(p1.time.duration, 0.004);
  const iw::LoadSpec& pr = s.loads[2];
  EXPECT_EQ(pr.type, iw::LoadType::edge_pressure);
  EXPECT_EQ(pr.set, "impact_face");
  EXPECT_DOUBLE_EQ(pr.pressure, 1.5e6);
  EXPECT_EQ(pr.time.type, iw::TimeFunctionType::table);
  EXPECT_EQ(pr.time.times, (std::vector<double>{0.0, 0.001, 0.003}));
  EXPECT_EQ(pr.time.factors, (std::vector<double>{0.0, 1.0, 0.25}));
  EXPECT_EQ(s.loads[3].type, iw::LoadType::gravity);
  EXPECT_EQ(s.loads[3].acceleration, Eigen::Vector2d(0.5, -9.81));
  EXPECT_EQ(s.loads[3].time.type, iw::TimeFunctionType::step);
  EXPECT_EQ(s.loads[3].time.t0, 0.002);
  EXPECT_EQ(s.loads[4].body, "plate");
  EXPECT_EQ(s.loads[4].acceleration, Eigen::Vector2d(0.0, -9.81));
  EXPECT_EQ(s.loads[4].time.type, iw::TimeFunctionType::constant);

  EXPECT_TRUE(s.damping.enabled);
  EXPECT_TRUE(s.damping.from_targets);
  EXPECT_EQ(s.damping.f1, 2.0);
  EXPECT_EQ(s.damping.zeta1, 0.05);
  EXPECT_EQ(s.damping.f2, 20.0);
  EXPECT_EQ(s.damping.zeta2, 0.02);
  EXPECT_NEAR(zeta_at(s.damping, 2.0), 0.05, 1e-14);
  EXPECT_NEAR(zeta_at(s.damping, 20.0), 0.02, 1e-14);

  EXPECT_TRUE(s.static_analysis.enabled);
  EXPECT_TRUE(s.modal.enabled);
  EXPECT_EQ(s.modal.n_modes, 12);
  EXPECT_TRUE(s.transient.enabled);
  EXPECT_DOUBLE_EQ(s.transient.duration, 0.05);
  EXPECT_DOUBLE_EQ(s.transient.dt, 1e-5);
  EXPECT_EQ(s.transient.theta1, 0.6);
  EXPECT_EQ(s.transient.theta2, 0.8);

  EXPECT_EQ(s.output.snapshots, (std::vector<double>{0.0, 0.01, 0.05}));  // sorted, deduplicated
  EXPECT_EQ(s.output.probe_every, 10);
  ASSERT_EQ(s.output.probes.size(), 2u);
  EXPECT_EQ(s.output.probes[0].name, "crest");
  EXPECT_EQ(s.output.probes[0].body, "wall");
  ASSERT_TRUE(s.output.probes[0].at.has_value());
  EXPECT_EQ(*s.output.probes[0].at, Eigen::Vector2d(1.5, 4.0));
  EXPECT_EQ(s.output.probes[1].set, "tip");
  EXPECT_EQ(s.output.probes[1].body, "plate");
  EXPECT_FALSE(s.output.probes[1].at.has_value());
  ASSERT_EQ(s.output.sections.size(), 1u);
  EXPECT_EQ(s.output.sections[0].name, "base");
  EXPECT_EQ(s.output.sections[0].body, "wall");
  EXPECT_EQ(s.output.sections[0].set, "bottom");
}

TEST(scene_loader, defaults_when_keys_are_absent) {
  const Scene s = load(kMinimal);
  EXPECT_EQ(s.title, "");
  const iw::BodySpec& b = s.bodies.at(0);
  EXPECT_EQ(b.thickness, 1.0);
  EXPECT_EQ(b.plane, iw::PlaneModel::stress);
  EXPECT_EQ(b.order, 1);
  EXPECT_EQ(b.mass, iw::MassModel::consistent);
  EXPECT_EQ(b.geometry.origin, Eigen::Vector2d::Zero());
  EXPECT_FALSE(b.geometry.structured);
  EXPECT_EQ(s.supports.at(0).body, "b");  // the only body
  EXPECT_TRUE(s.supports.at(0).fix_x);
  EXPECT_FALSE(s.supports.at(0).fix_y);
  ASSERT_EQ(s.loads.size(), 2u);
  EXPECT_EQ(s.loads[0].body, "b");
  EXPECT_EQ(s.loads[0].acceleration, Eigen::Vector2d(0.0, -9.81));
  EXPECT_EQ(s.loads[0].time.type, iw::TimeFunctionType::constant);
  EXPECT_EQ(s.loads[1].body, "b");
  EXPECT_EQ(s.output.probes.at(0).body, "b");
  EXPECT_EQ(s.output.sections.at(0).body, "b");
  EXPECT_FALSE(s.damping.enabled);
  EXPECT_FALSE(s.static_analysis.enabled);
  EXPECT_TRUE(s.modal.enabled);
  EXPECT_EQ(s.modal.n_modes, 6);
  EXPECT_FALSE(s.transient.enabled);
  EXPECT_TRUE(s.output.snapshots.empty());
  EXPECT_EQ(s.output.probe_every, 1);

  const Scene t =
      load(with(kMinimal, "[analysis.modal]", "[analysis.transient]\nduration = 1\ndt = 0.5"));
  EXPECT_EQ(t.transient.theta1, 0.5);
  EXPECT_EQ(t.transient.theta2, 0.5);
  EXPECT_FALSE(t.modal.enabled);
  // theta2 follows theta1 when only theta1 is given, so the pair stays stable.
  const Scene u = load(with(kMinimal, "[analysis.modal]",
                            "[analysis.transient]\nduration = 1\ndt = 0.5\ntheta1 = 0.7"));
  EXPECT_EQ(u.transient.theta2, 0.7);

  const Scene z = load(with(kMinimal, "type = \"rectangle\"\nwidth = 1",
                            "type = \"trapezoid\"\nbase_width = 1\ntop_width = 0.5"));
  EXPECT_EQ(z.bodies[0].geometry.vertical, iw::VerticalFace::back);
}

TEST(scene_loader, every_enum_value) {
  const std::pair<const char*, iw::PlaneModel> planes[] = {{"stress", iw::PlaneModel::stress},
                                                           {"strain", iw::PlaneModel::strain}};
  for (const auto& [text, value] : planes)
    EXPECT_EQ(load(with(kMinimal, "material = \"m\"",
                        "material = \"m\"\nplane = \"" + std::string(text) + "\""))
                  .bodies[0]
                  .plane,
              value);
  const std::pair<const char*, iw::MassModel> masses[] = {{"consistent", iw::MassModel::consistent},
                                                          {"lumped", iw::MassModel::lumped}};
  for (const auto& [text, value] : masses)
    EXPECT_EQ(load(with(kMinimal, "material = \"m\"",
                        "material = \"m\"\nmass = \"" + std::string(text) + "\""))
                  .bodies[0]
                  .mass,
              value);
  for (int order : {1, 2})
    EXPECT_EQ(load(with(kMinimal, "material = \"m\"",
                        "material = \"m\"\norder = " + std::to_string(order)))
                  .bodies[0]
                  .order,
              order);
  const std::pair<const char*, iw::VerticalFace> faces[] = {{"back", iw::VerticalFace::back},
                                                            {"impact", iw::VerticalFace::impact},
                                                            {"none", iw::VerticalFace::none}};
  for (const auto& [text, value] : faces) {
    const Scene s = load(with(kMinimal, "type = \"rectangle\"\nwidth = 1",
                              "type = \"trapezoid\"\nbase_width = 1\ntop_width = 1\nvertical = \"" +
                                  std::string(text) + "\""));
    EXPECT_EQ(s.bodies[0].geometry.type, iw::GeometryType::trapezoid);
    EXPECT_EQ(s.bodies[0].geometry.vertical, value);
  }
  const std::pair<const char*, iw::TimeFunctionType> times[] = {
      {"{ type = \"constant\" }", iw::TimeFunctionType::constant},
      {"{ type = \"step\", t0 = 0.5 }", iw::TimeFunctionType::step},
      {"{ type = \"ramp\", duration = 1 }", iw::TimeFunctionType::ramp},
      {"{ type = \"pulse\", t0 = 1, duration = 1 }", iw::TimeFunctionType::pulse},
      {"{ type = \"table\", times = [0, 1], factors = [1, 0] }", iw::TimeFunctionType::table}};
  for (const auto& [text, value] : times)
    EXPECT_EQ(load(with(kMinimal, "force = [1, 2]", "force = [1, 2]\ntime = " + std::string(text)))
                  .loads[1]
                  .time.type,
              value);
  // The geometry types rectangle and trapezoid are above; msh is in file_handling.
  const Scene e = load(with(kMinimal, "type = \"point\"\nset = \"top\"\nforce = [1, 2]",
                            "type = \"edge_pressure\"\nset = \"top\"\npressure = -2e5"));
  EXPECT_EQ(e.loads[1].type, iw::LoadType::edge_pressure);
  EXPECT_EQ(e.loads[1].pressure, -2e5);
}

TEST(scene_loader, integers_are_accepted_for_floats) {
  const Scene s = load(with(kMinimal, "width = 1", "width = 3"));
  EXPECT_EQ(s.bodies[0].geometry.width, 3.0);
  EXPECT_EQ(s.materials[0].poisson_ratio, 0.0);
}
TEST(scene_loader, file_handling) {
  const fs::path dir = scratch_dir("file_handling");
  fs::create_directories(dir / "meshes");
  std::ofstream(dir / "meshes" / "wall.msh") << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  const std::string text =
      with(kMinimal, "type = \"rectangle\"\nwidth = 1\nheight = 2\nelement_size = 0.5",
           "type = \"msh\"\nfile = \"meshes/../meshes/wall.msh\"");
  std::ofstream(dir / "scene.toml") << text;

  const Scene s = iw::load_scene_file((dir / "scene.toml").string());
  const fs::path expected = fs::absolute(dir / "meshes" / "wall.msh").lexically_normal();
  EXPECT_EQ(s.bodies[0].geometry.type, iw::GeometryType::msh_file);
  EXPECT_EQ(s.bodies[0].geometry.file, expected.string());
  EXPECT_EQ(s.source_path, (dir / "scene.toml").string());
  EXPECT_EQ(s.source_text, text);
  // From text, relative paths resolve against base_dir instead.
  EXPECT_EQ(iw::load_scene_text(text, "mem.toml", {}, dir.string()).bodies[0].geometry.file,
            expected.string());
  const std::string missing = error_of(text);  // base_dir "." has no meshes/wall.msh
  EXPECT_NE(missing.find("bodies[0].geometry.file: mesh file not found: "), std::string::npos)
      << missing;

  const std::string nowhere = (dir / "no_such_scene.toml").string();
  try {
    iw::load_scene_file(nowhere);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), nowhere + ": scene file not found");
  }
  EXPECT_THROW(iw::load_scene_file(dir.string()), InputError);
}

// ---------------------------------------------------------------------------------- units

TEST(scene_units, scalar_unit_strings_convert_to_si) {
  const std::pair<std::string, double> moduli[] = {{"\"30 GPa\"", 30e9},   {"\"200 MPa\"", 200e6},
                                                   {"\"500 kPa\"", 500e3}, {"\"1e5 Pa\"", 1e5},
                                                   {"\"2.5GPa\"", 2.5e9},  {"\" +4 GPa \"", 4e9}};
  for (const auto& [text, si] : moduli)
    EXPECT_DOUBLE_EQ(load(with(kMinimal, "E = 1e9", "E = " + text)).materials[0].youngs_modulus, si)
        << text;
  const std::pair<std::string, double> densities[] = {{"\"2.4 t/m3\"", 2400.0},
                                                      {"\"7850 kg/m3\"", 7850.0}};
  for (const auto& [text, si] : densities)
    EXPECT_DOUBLE_EQ(load(with(kMinimal, "rho = 1000", "rho = " + text)).materials[0].density, si);
  const std::pair<std::string, double> lengths[] = {
      {"\"5 cm\"", 0.05}, {"\"50 mm\"", 0.05}, {"\"0.05 m\"", 0.05}};
  for (const auto& [text, si] : lengths)
    EXPECT_DOUBLE_EQ(load(with(kMinimal, "element_size = 0.5", "element_size = " + text))
                         .bodies[0]
                         .geometry.element_size,
                     si);
  const std::pair<std::string, double> steps[] = {
      {"\"1e-6 s\"", 1e-6}, {"\"2 ms\"", 2e-3}, {"\"10 us\"", 1e-5}, {"\"0.5 s\"", 0.5}};
  for (const auto& [text, si] : steps)
    EXPECT_DOUBLE_EQ(load(with(kMinimal, "[analysis.modal]",
                               "[analysis.transient]\nduration = \"1 s\"\ndt = " + text))
                         .transient.dt,
                     si);
  const Scene f = load(with(kMinimal, "force = [1, 2]", "force = [\"0 kN\", \"-10 kN\"]"));
  EXPECT_EQ(f.loads[1].force, Eigen::Vector2d(0.0, -10e3));
  const Scene m = load(with(kMinimal, "force = [1, 2]", "force = [\"1 MN\", \"3 N\"]"));
  EXPECT_EQ(m.loads[1].force, Eigen::Vector2d(1e6, 3.0));
  const Scene p = load(with(kMinimal, "type = \"point\"\nset = \"top\"\nforce = [1, 2]",
                            "type = \"edge_pressure\"\nset = \"top\"\npressure = \"-0.2 MPa\""));
  EXPECT_DOUBLE_EQ(p.loads[1].pressure, -2e5);
}

TEST(scene_units, wrong_units_list_the_allowed_ones) {
  const std::string m = error_of(with(kMinimal, "element_size = 0.5", "element_size = \"5 km\""));
  EXPECT_NE(m.find("(allowed units: m, cm, mm)"), std::string::npos) << m;
  const std::string e = error_of(with(kMinimal, "E = 1e9", "E = \"30 mm\""));
  EXPECT_NE(e.find("(allowed units: Pa, kPa, MPa, GPa)"), std::string::npos) << e;
  const std::string n = error_of(with(kMinimal, "nu = 0", "nu = \"0.3 Pa\""));
  EXPECT_NE(n.find("materials[0].nu: must be a number (got string \"0.3 Pa\")"), std::string::npos)
      << n;
  const std::string bare = error_of(with(kMinimal, "E = 1e9", "E = \"GPa\""));
  EXPECT_NE(bare.find("must be a number [Pa] or a string \"VALUE UNIT\""), std::string::npos)
      << bare;
}

// -------------------------------------------------------------------------------- damping

TEST(scene_damping, targets_give_coefficients_that_reproduce_both_ratios) {
  const double cases[][4] = {{1.0, 0.05, 10.0, 0.05},
                             {2.0, 0.02, 50.0, 0.03},
                             {30.0, 0.01, 3.0, 0.05},
                             {0.5, 0.0, 5.0, 0.0},
                             {4.0, 0.1, 8.0, 0.05}};
  for (const auto& c : cases) {
    std::ostringstream damping;
    damping.precision(17);
    damping << "[damping]\ntargets = [[" << c[0] << ", " << c[1] << "], [" << c[2] << ", " << c[3]
            << "]]\n";
    const Scene s = load(std::string(kMinimal) + damping.str());
    SCOPED_TRACE(damping.str());
    EXPECT_TRUE(s.damping.enabled);
    EXPECT_TRUE(s.damping.from_targets);
    EXPECT_GE(s.damping.a0, 0.0);
    EXPECT_GE(s.damping.a1, 0.0);
    EXPECT_NEAR(zeta_at(s.damping, c[0]), c[1], 1e-12);
    EXPECT_NEAR(zeta_at(s.damping, c[2]), c[3], 1e-12);
    EXPECT_EQ(s.damping.f1, c[0]);
    EXPECT_EQ(s.damping.zeta1, c[1]);
    EXPECT_EQ(s.damping.f2, c[2]);
    EXPECT_EQ(s.damping.zeta2, c[3]);
  }
}

TEST(scene_damping, direct_coefficients) {
  const Scene s = load(std::string(kMinimal) + "[damping]\na0 = 0.5\na1 = \"2 ms\"\n");
  EXPECT_TRUE(s.damping.enabled);
  EXPECT_FALSE(s.damping.from_targets);
  EXPECT_EQ(s.damping.a0, 0.5);
  EXPECT_DOUBLE_EQ(s.damping.a1, 2e-3);
  const Scene m = load(std::string(kMinimal) + "[damping]\ntype = \"rayleigh\"\na0 = 0.5\n");
  EXPECT_EQ(m.damping.a0, 0.5);
  EXPECT_EQ(m.damping.a1, 0.0);
  const std::string mixed =
      error_of(std::string(kMinimal) + "[damping]\na1 = 1e-3\ntargets = [[1, 0.05], [2, 0.05]]\n");
  EXPECT_NE(mixed.find("not both"), std::string::npos) << mixed;
}

// ----------------------------------------------------------------------- the documentation

// The complete example in docs/scene-format.md must load, so that the docs cannot drift.
TEST(scene_loader, documented_example_loads) {
  const std::string doc = read_text(fs::path(IW_SOURCE_DIR) / "docs" / "scene-format.md");
  const std::size_t head = doc.find("## Complete example");
  ASSERT_NE(head, std::string::npos);
  const std::size_t begin = doc.find("```toml\n", head);
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```\n", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const Scene s = iw::load_scene_text(doc.substr(begin + 8, end - begin - 8), "scene-format.md");
  EXPECT_FALSE(s.bodies.empty());
  EXPECT_TRUE(s.transient.enabled);
}

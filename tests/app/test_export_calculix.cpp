// The CalculiX deck writer (workflows/export_calculix.h, docs/calculix.md) on hand-made runs: node,
// element and set counts and the element type; the amplitude tables keep the recorded impulse
// of every node and direction (their integral against sum mean x interval); the step starts at
// the first interface load when the wall rests before it; plane stress takes the thin section
// with every force scaled; T6 keeps impactwall's node order; --exact ties one mid node per
// edge; --static writes the scene's loads; and the refusals (no record, a record of zeros, an
// element outside the mesh, --exact on T6).
#include "workflows/export_calculix.h"

#include "core/error.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace iw {
namespace {

Scene wall_scene(PlaneModel plane, double thickness) {
  Scene s;
  s.source_path = "test.toml";
  s.title = "deck test";
  s.materials.push_back({"concrete", 30e9, 0.2, 2400.0});
  BodySpec b;
  b.name = "wall";
  b.material = "concrete";
  b.plane = plane;
  b.thickness = thickness;
  s.bodies.push_back(b);
  s.supports.push_back({"", "bottom", true, true});
  s.transient.enabled = true;
  s.transient.dt = 1e-6;
  s.transient.duration = 1e-4;
  return s;
}

// A record of `rows` steps of 1e-6 s on the top nodes: zero for the first `quiet` rows, then a
// pulse with a sudden start, x and y, different on each node.
StoredResults run_with_record(const FeMesh& mesh, int rows, int quiet) {
  StoredResults r;
  r.path = "run/results.h5";
  r.mesh = mesh;
  r.has_discs = true;
  StoredInterfaceLoads il;
  il.dt = 1e-6;
  il.nodes = mesh.node_sets.at("top");
  il.force = Eigen::MatrixXd::Zero(rows, 2 * static_cast<Eigen::Index>(il.nodes.size()));
  for (int k = 0; k < rows; ++k) {
    il.t_start.push_back(k * 1e-6);
    il.t_end.push_back((k + 1) * 1e-6);
    if (k < quiet) continue;
    for (std::size_t i = 0; i < il.nodes.size(); ++i) {
      if (i == 1) continue;   // one node never loaded
      const double s = std::sin(0.05 * (k - quiet)) + 1.5;
      il.force(k, static_cast<Eigen::Index>(2 * i)) = 1e5 * s * static_cast<double>(i + 1);
      il.force(k, static_cast<Eigen::Index>(2 * i + 1)) = -2e4 * s * (k % 2 == 0 ? 1.0 : 0.9);
    }
  }
  r.interface_loads = il;
  return r;
}

// The deck's *AMPLITUDE tables by name.
std::map<std::string, std::vector<AmplitudePoint>> tables(const std::string& deck) {
  std::map<std::string, std::vector<AmplitudePoint>> out;
  std::istringstream in(deck);
  std::string line, name;
  while (std::getline(in, line)) {
    if (line.rfind("*AMPLITUDE, NAME=", 0) == 0) {
      name = line.substr(17);
      out[name];
      continue;
    }
    if (line.empty() || line[0] == '*') {
      name.clear();
      continue;
    }
    if (name.empty()) continue;
    std::vector<double> v;
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) v.push_back(std::stod(f));
    for (std::size_t i = 0; i + 1 < v.size(); i += 2) out[name].push_back({v[i], v[i + 1]});
  }
  return out;
}

// Lines of the deck's data block after the card that starts with `card`.
std::vector<std::string> block(const std::string& deck, const std::string& card) {
  std::vector<std::string> out;
  std::istringstream in(deck);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '*') {
      if (inside) break;
      inside = line.rfind(card, 0) == 0;
      continue;
    }
    if (inside) out.push_back(line);
  }
  return out;
}

double recorded_impulse(const StoredInterfaceLoads& il, Eigen::Index col, double scale = 1.0) {
  double sum = 0.0;
  for (Eigen::Index k = 0; k < il.force.rows(); ++k)
    sum += il.force(k, col) * (il.t_end[static_cast<std::size_t>(k)] -
                               il.t_start[static_cast<std::size_t>(k)]);
  return scale * sum;
}

TEST(IntervalMeanTable, IntegralIsTheImpulse) {
  const std::vector<double> t0{0.0, 0.5, 1.0, 1.5}, t1{0.5, 1.0, 1.5, 2.0};
  const std::vector<double> mean{0.0, 4.0, 4.0, -2.0};
  const std::vector<AmplitudePoint> table = interval_mean_table(t0, t1, mean, 0.0);
  // (0, 0), (0.25, 0), (0.75, 4), (1.25, 4), (1.75, -2), (2, -2): none on a flat run of three.
  ASSERT_EQ(table.size(), 6u);
  EXPECT_DOUBLE_EQ(table[2].t, 0.75);
  EXPECT_DOUBLE_EQ(table_integral(table, 0.0, 2.0), 0.5 * (0.0 + 4.0 + 4.0 - 2.0));
  // Held beyond the ends.
  EXPECT_DOUBLE_EQ(table_integral(table, 2.0, 3.0), -2.0);
  EXPECT_DOUBLE_EQ(table_integral(table, -1.0, 0.0), 0.0);
  // A long flat run keeps only its ends.
  const std::vector<double> flat(10, 3.0);
  std::vector<double> a(10), b(10);
  for (int k = 0; k < 10; ++k) a[static_cast<std::size_t>(k)] = k, b[static_cast<std::size_t>(k)] = k + 1;
  EXPECT_EQ(interval_mean_table(a, b, flat, 0.0).size(), 2u);
}

TEST(CalculixDeck, PlaneStrainT3CountsAndImpulse) {
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 4, 8, 1);
  const Scene scene = wall_scene(PlaneModel::strain, 1.0);
  const StoredResults run = run_with_record(mesh, 300, 0);
  const CalculixDeck d = calculix_deck(scene, run, {});
  EXPECT_EQ(d.element_type, "CPE3");
  EXPECT_EQ(d.nodes, mesh.n_nodes());
  EXPECT_EQ(d.elements, mesh.n_elements());
  EXPECT_EQ(block(d.text, "*NODE, NSET=NALL").size(), static_cast<std::size_t>(mesh.n_nodes()));
  const std::vector<std::string> els = block(d.text, "*ELEMENT, TYPE=CPE3");
  ASSERT_EQ(els.size(), static_cast<std::size_t>(mesh.n_elements()));
  EXPECT_EQ(els[3], std::to_string(4) + ", " + std::to_string(mesh.elements(3, 0) + 1) + ", " +
                        std::to_string(mesh.elements(3, 1) + 1) + ", " +
                        std::to_string(mesh.elements(3, 2) + 1));
  EXPECT_EQ(d.thickness, 1.0);
  EXPECT_EQ(d.force_scale, 1.0);
  EXPECT_EQ(d.origin, 0.0);
  EXPECT_EQ(d.increments, 300);
  EXPECT_NE(d.text.find("*DYNAMIC, DIRECT, ALPHA=0\n1e-06, 0.0003"), std::string::npos);
  EXPECT_NE(d.text.find("*BOUNDARY\nSUPPORT_1, 1, 1\nSUPPORT_1, 2, 2\n"), std::string::npos);
  // The supports' set is the mesh's bottom nodes.
  EXPECT_EQ(block(d.text, "*NSET, NSET=SUPPORT_1").size(),
            (mesh.node_sets.at("bottom").size() + 9) / 10);
  const StoredInterfaceLoads& il = *run.interface_loads;
  const int loaded = static_cast<int>(il.nodes.size()) - 1;
  EXPECT_EQ(d.loaded_nodes, loaded);
  EXPECT_EQ(d.amplitudes, 2 * loaded);
  // Every table's impulse is its node and direction's recorded impulse.
  const auto t = tables(d.text);
  ASSERT_EQ(t.size(), static_cast<std::size_t>(2 * loaded));
  double x = 0.0, y = 0.0;
  for (std::size_t i = 0; i < il.nodes.size(); ++i)
    for (int c = 0; c < 2; ++c) {
      const std::string name =
          "LOAD_N" + std::to_string(il.nodes[i] + 1) + (c == 0 ? "_X" : "_Y");
      const double want = recorded_impulse(il, static_cast<Eigen::Index>(2 * i + c));
      (c == 0 ? x : y) += want;
      if (i == 1) {
        EXPECT_EQ(t.count(name), 0u) << name;
        continue;
      }
      ASSERT_EQ(t.count(name), 1u) << name;
      EXPECT_NEAR(table_integral(t.at(name), 0.0, d.duration), want, 1e-12 * std::abs(want))
          << name;
      EXPECT_NE(d.text.find("*CLOAD, AMPLITUDE=" + name + "\n" + std::to_string(il.nodes[i] + 1) +
                            ", " + std::to_string(c + 1) + ", 1.\n"),
                std::string::npos);
    }
  EXPECT_NEAR(d.impulse_x, x, 1e-12 * std::abs(x));
  EXPECT_NEAR(d.impulse_y, y, 1e-12 * std::abs(y));
}

TEST(CalculixDeck, StartsAtTheFirstLoadWhenTheWallRests) {
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 4, 1);
  const Scene scene = wall_scene(PlaneModel::strain, 1.0);
  const StoredResults run = run_with_record(mesh, 200, 120);
  const CalculixDeck d = calculix_deck(scene, run, {});
  EXPECT_DOUBLE_EQ(d.origin, 120e-6);
  EXPECT_EQ(d.increments, 80);
  const StoredInterfaceLoads& il = *run.interface_loads;
  EXPECT_NEAR(d.impulse_x, recorded_impulse(il, 0) + recorded_impulse(il, 4), 1e-9);
  // --from-zero: the whole record; the same impulse.
  CalculixOptions o;
  o.from_zero = true;
  const CalculixDeck z = calculix_deck(scene, run, o);
  EXPECT_EQ(z.origin, 0.0);
  EXPECT_EQ(z.increments, 200);
  EXPECT_NEAR(z.impulse_x, d.impulse_x, 1e-9);
  // A wall with a load of its own does not rest: the step starts at 0.
  Scene loaded = scene;
  LoadSpec g;
  g.type = LoadType::gravity;
  loaded.loads.push_back(g);
  const CalculixDeck w = calculix_deck(loaded, run, {});
  EXPECT_EQ(w.origin, 0.0);
  EXPECT_NE(w.text.find("*DLOAD\nEALL, GRAV, 9.81, 0., -1., 0.\n"), std::string::npos);
  EXPECT_EQ(w.text.find("*STATIC"), std::string::npos);
  // Starting in equilibrium under a constant load it rests again: a *STATIC step, then the
  // transient from the first interface load.
  loaded.transient.static_start = true;
  const CalculixDeck e = calculix_deck(loaded, run, {});
  EXPECT_DOUBLE_EQ(e.origin, 120e-6);
  EXPECT_NE(e.text.find("*STEP\n*STATIC\n*DLOAD\nEALL, GRAV, 9.81, 0., -1., 0.\n"),
            std::string::npos);
  // A load that changes in time keeps t = 0.
  loaded.loads[0].time.type = TimeFunctionType::ramp;
  loaded.loads[0].time.duration = 1e-5;
  EXPECT_EQ(calculix_deck(loaded, run, {}).origin, 0.0);
}

TEST(CalculixDeck, CoarserIncrementKeepsTheTable) {
  // --increment-steps K: CalculiX's increment is K of the run's steps, the step and the load's
  // tables are the same; a K that does not divide the steps is refused with one that does.
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 4, 1);
  const Scene scene = wall_scene(PlaneModel::strain, 1.0);
  const StoredResults run = run_with_record(mesh, 200, 0);
  const CalculixDeck one = calculix_deck(scene, run, {});
  CalculixOptions o;
  o.increment_steps = 40;
  const CalculixDeck d = calculix_deck(scene, run, o);
  EXPECT_DOUBLE_EQ(d.dt, 40e-6);
  EXPECT_EQ(d.increments, 5);
  EXPECT_DOUBLE_EQ(d.duration, one.duration);
  EXPECT_NE(d.text.find("*DYNAMIC, DIRECT, ALPHA=0\n4e-05, 0.0002"), std::string::npos);
  const auto coarse = tables(d.text), fine = tables(one.text);
  ASSERT_EQ(coarse.size(), fine.size());
  for (const auto& [name, table] : fine) {
    ASSERT_EQ(coarse.count(name), 1u) << name;
    ASSERT_EQ(coarse.at(name).size(), table.size()) << name;
    for (std::size_t k = 0; k < table.size(); ++k) {
      EXPECT_EQ(coarse.at(name)[k].t, table[k].t) << name;
      EXPECT_EQ(coarse.at(name)[k].a, table[k].a) << name;
    }
  }
  EXPECT_NEAR(d.impulse_x, one.impulse_x, 1e-12 * std::abs(one.impulse_x));
  o.increment_steps = 30;
  try {
    (void)calculix_deck(scene, run, o);
    FAIL() << "30 does not divide 200 steps";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("25 is the nearest below"), std::string::npos) << e.what();
  }
}

TEST(CalculixDeck, PlaneStressThinSectionScalesTheForces) {
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 4, 1);
  const Scene scene = wall_scene(PlaneModel::stress, 0.8);
  const StoredResults run = run_with_record(mesh, 50, 0);
  const CalculixDeck d = calculix_deck(scene, run, {});
  EXPECT_EQ(d.element_type, "CPS3");
  EXPECT_EQ(d.thickness, 0.01);
  EXPECT_DOUBLE_EQ(d.force_scale, 0.01 / 0.8);
  EXPECT_NE(d.text.find("*SOLID SECTION, ELSET=EALL, MATERIAL=concrete\n0.01\n"), std::string::npos);
  const StoredInterfaceLoads& il = *run.interface_loads;
  const auto t = tables(d.text);
  const std::string name = "LOAD_N" + std::to_string(il.nodes[0] + 1) + "_X";
  const double want = recorded_impulse(il, 0, 0.01 / 0.8);
  EXPECT_NEAR(table_integral(t.at(name), 0.0, d.duration), want, 1e-12 * std::abs(want));
}

TEST(CalculixDeck, T6KeepsTheNodeOrder) {
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 4, 2);
  const StoredResults run = run_with_record(mesh, 20, 0);
  const CalculixDeck d = calculix_deck(wall_scene(PlaneModel::strain, 1.0), run, {});
  EXPECT_EQ(d.element_type, "CPE6");
  const std::vector<std::string> els = block(d.text, "*ELEMENT, TYPE=CPE6");
  ASSERT_EQ(els.size(), static_cast<std::size_t>(mesh.n_elements()));
  for (int e : {0, 5}) {
    std::string want = std::to_string(e + 1);
    for (int k = 0; k < 6; ++k) want += ", " + std::to_string(mesh.elements(e, k) + 1);
    EXPECT_EQ(els[static_cast<std::size_t>(e)], want);
  }
  CalculixOptions exact;
  exact.exact = true;
  EXPECT_THROW(calculix_deck(wall_scene(PlaneModel::strain, 1.0), run, exact), InputError);
}

TEST(CalculixDeck, ExactMassTiesOneMidNodePerEdge) {
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 3, 1);
  const StoredResults run = run_with_record(mesh, 20, 0);
  CalculixOptions o;
  o.exact = true;
  const CalculixDeck d = calculix_deck(wall_scene(PlaneModel::strain, 1.0), run, o);
  EXPECT_EQ(d.element_type, "CPE6");
  std::set<std::pair<int, int>> edges;
  for (int e = 0; e < mesh.n_elements(); ++e)
    for (int k = 0; k < 3; ++k)
      edges.insert(std::minmax(mesh.elements(e, k), mesh.elements(e, (k + 1) % 3)));
  EXPECT_EQ(block(d.text, "*NODE, NSET=NALL").size(), mesh.n_nodes() + edges.size());
  // Two equations (x, y) of two lines each per mid node: "3" and the three terms.
  const std::vector<std::string> eq = block(d.text, "*EQUATION");
  ASSERT_EQ(eq.size(), 4 * edges.size());
  EXPECT_EQ(eq[0], "3");
  // Element 1's first mid node sits on its edge 0-1 and is tied to those corners.
  const std::vector<std::string> els = block(d.text, "*ELEMENT, TYPE=CPE6");
  std::vector<int> ids;
  std::istringstream f(els[0]);
  std::string v;
  while (std::getline(f, v, ',')) ids.push_back(std::stoi(v));
  ASSERT_EQ(ids.size(), 7u);
  const int a = ids[1], b = ids[2], m = ids[4];
  EXPECT_GT(m, mesh.n_nodes());
  const std::string tie = std::to_string(m) + ", 1, 1., " + std::to_string(std::min(a, b)) +
                          ", 1, -0.5, " + std::to_string(std::max(a, b)) + ", 1, -0.5";
  EXPECT_NE(std::find(eq.begin(), eq.end(), tie), eq.end()) << tie;
}

TEST(CalculixDeck, StaticStepHoldsTheSceneLoads) {
  FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 4, 1);
  int corner = -1;
  for (int n = 0; n < mesh.n_nodes(); ++n)
    if (mesh.nodes(n, 0) == 0.5 && mesh.nodes(n, 1) == 1.0) corner = n;
  ASSERT_GE(corner, 0);
  mesh.node_sets["corner"] = {corner};
  Scene scene = wall_scene(PlaneModel::strain, 1.0);
  scene.transient = {};
  scene.static_analysis.enabled = true;
  LoadSpec p;
  p.type = LoadType::point;
  p.set = "top";   // several nodes: refused as in impactwall
  p.force = Eigen::Vector2d(1e5, -5e4);
  scene.loads.push_back(p);
  StoredResults run;
  run.path = "static/results.h5";
  run.mesh = mesh;
  CalculixOptions o;
  o.static_step = true;
  EXPECT_THROW(calculix_deck(scene, run, o), InputError);
  scene.loads[0].set = "corner";   // the top right corner node
  const CalculixDeck d = calculix_deck(scene, run, o);
  EXPECT_NE(d.text.find("*STEP\n*STATIC\n*CLOAD\n"), std::string::npos);
  const std::vector<std::string> loads = block(d.text, "*CLOAD");
  ASSERT_EQ(loads.size(), 2u);
  EXPECT_EQ(loads[0], std::to_string(corner + 1) + ", 1, 1e+05");
  EXPECT_EQ(loads[1], std::to_string(corner + 1) + ", 2, -50000.");
  // Every node and element printed once.
  EXPECT_EQ(d.printed_nodes.size(), static_cast<std::size_t>(mesh.n_nodes()));
  EXPECT_EQ(d.printed_elements.size(), static_cast<std::size_t>(mesh.n_elements()));
}

TEST(CalculixDeck, Refusals) {
  const FeMesh mesh = test::structured_rectangle(0.5, 1.0, 2, 4, 1);
  const Scene scene = wall_scene(PlaneModel::strain, 1.0);
  StoredResults run = run_with_record(mesh, 30, 0);
  CalculixOptions bad;
  bad.print_elements = {mesh.n_elements()};
  EXPECT_THROW(calculix_deck(scene, run, bad), InputError);
  // All zeros: no rock touched the wall.
  StoredResults zero = run;
  zero.interface_loads->force.setZero();
  try {
    calculix_deck(scene, zero, {});
    ADD_FAILURE() << "a record of zeros was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("zero over the whole run"), std::string::npos) << e.what();
  }
  // A coupled run without the record.
  run.interface_loads.reset();
  try {
    calculix_deck(scene, run, {});
    ADD_FAILURE() << "a coupled run without the record was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--set output.interface_loads=true"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(export_run("run", "abaqus", "out", {}), InputError);
}

}  // namespace
}  // namespace iw

// Design codes against hand calculations: a wall under known static loads (self weight and a
// horizontal load at its top) for overturning and sliding, through the FE reactions; stress
// states against the design strengths; height, rocks passed, accumulation; the UNI 11211-4
// design energy; and the error messages for unknown codes and classes.
#include "core/error.h"
#include "core/fem/fe_model.h"
#include "core/scene/scene.h"
#include "standards/design_code.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <string>

namespace iw::standards {
namespace {

const Check& find(const std::vector<Check>& checks, const std::string& name) {
  for (const Check& c : checks)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

TEST(design_codes, WallUnderKnownStaticLoadsOverturningAndSlidingByHand) {
  // Block B = 0.5 m wide, H = 1 m high, t = 1 m, rho = 2400 kg/m3, fixed at its base; gravity
  // and P = 2 kN horizontal at the top. By hand: N = W = rho g B H t = 11772 N, V = P,
  // M about the base centre = P H (W acts at the centre of a rectangle).
  const double b = 0.5, h = 1.0, rho = 2400.0, g = 9.81, p = 2000.0;
  Elastic2D mat;
  mat.youngs_modulus = 30e9;
  mat.poisson_ratio = 0.2;
  mat.density = rho;
  FeModel model(test::structured_rectangle(b, h, 4, 8, 1), mat, MassModel::consistent);
  const std::vector<int>& base = model.node_set("bottom");
  model.fix_nodes(base, true, true);
  const std::vector<int>& top = model.node_set("top");
  Eigen::VectorXd f = model.gravity({0.0, -g});
  f += model.point_load_at_node(top.front(), {p, 0.0});
  const Eigen::VectorXd u = model.solve_static(f);
  const SectionResultants s = section_resultants(model.mesh(), base, model.reactions(u, f));
  const double w = rho * g * b * h;
  ASSERT_NEAR(s.normal, w, 1e-9 * w);

  DesignResults r;
  r.base_normal = {s.normal};
  r.base_shear = {s.shear};
  r.base_moment = {s.moment};
  r.base_width = b;
  const Check ot = overturning_check(r, 2.0, "test", false);
  const Check sl = sliding_check(r, 0.6, 1.5, "test", false);
  const double fs_ot = w * (b / 2.0) / (p * h);   // 1.4715
  const double fs_sl = 0.6 * w / p;               // 3.5316
  EXPECT_NEAR(ot.capacity, fs_ot, 1e-9 * fs_ot);
  EXPECT_NEAR(ot.utilization, 2.0 / fs_ot, 1e-9);
  EXPECT_FALSE(ot.pass);   // 1.47 < 2.0
  EXPECT_NEAR(sl.capacity, fs_sl, 1e-9 * fs_sl);
  EXPECT_TRUE(sl.pass);
  // Over a history the smallest factor governs.
  r.base_normal = {w, w, w};
  r.base_shear = {0.0, 2.0 * p, p};
  r.base_moment = {0.0, 2.0 * p * h, p * h};
  EXPECT_NEAR(overturning_check(r, 2.0, "test", false).capacity, fs_ot / 2.0, 1e-12);
  EXPECT_NEAR(sliding_check(r, 0.6, 1.5, "test", false).capacity, fs_sl / 2.0, 1e-12);
  // An instant that pulls the base up leaves nothing to resist.
  r.base_normal = {w, -w};
  r.base_shear = {p, p};
  r.base_moment = {p * h, p * h};
  EXPECT_EQ(overturning_check(r, 2.0, "test", false).capacity, 0.0);
  EXPECT_EQ(sliding_check(r, 0.6, 1.5, "test", false).capacity, 0.0);
  EXPECT_FALSE(sliding_check(r, 0.6, 1.5, "test", false).pass);
}

TEST(design_codes, StressStatesAgainstTheDesignStrengthsByHand) {
  DesignInputs in;
  in.concrete = "C30/37";
  in.gamma_c = 1.4;
  DesignResults r;
  r.max_principal_tension = 1.2e6;
  r.max_principal_compression = 10e6;
  const std::vector<Check> c = concrete_stress_checks(in, r);
  // fctk,0.05 / gamma_c = 0.7 * 2.9 / 1.4 = 1.45 MPa; fcd = 30 / 1.4 = 21.43 MPa.
  EXPECT_NEAR(find(c, "concrete tension").capacity, 1.45e6, 1.0);
  EXPECT_NEAR(find(c, "concrete tension").utilization, 1.2 / 1.45, 1e-12);
  EXPECT_TRUE(find(c, "concrete tension").pass);
  EXPECT_NEAR(find(c, "concrete compression").capacity, 30e6 / 1.4, 1.0);
  EXPECT_NEAR(find(c, "concrete compression").utilization, 10.0 / (30.0 / 1.4), 1e-12);
  r.max_principal_tension = 1.5e6;
  EXPECT_FALSE(concrete_stress_checks(in, r).front().pass);
  in.concrete = "C25/30";   // 0.7 * 2.6 / 1.4 = 1.3 MPa
  EXPECT_NEAR(concrete_stress_checks(in, r).front().capacity, 1.3e6, 1.0);
}

TEST(design_codes, TheSingularCornerNoteGoesWithThePeakThatSitsThere) {
  DesignInputs in;
  in.concrete = "C30/37";
  in.gamma_c = 1.4;
  DesignResults r;
  r.max_principal_tension = 1.2e6;
  r.max_principal_compression = 10e6;
  r.compression_at_corner = true;   // the compression peak at the support corner, not the tension
  std::vector<Check> c = concrete_stress_checks(in, r);
  EXPECT_TRUE(find(c, "concrete tension").note.empty());
  EXPECT_NE(find(c, "concrete compression").note.find("singular"), std::string::npos);
  r.compression_at_corner = false;
  r.tension_at_corner = true;
  c = concrete_stress_checks(in, r);
  EXPECT_NE(find(c, "concrete tension").note.find("singular"), std::string::npos);
  EXPECT_TRUE(find(c, "concrete compression").note.empty());
}

TEST(design_codes, Nbr11682HeightPassedAndAccumulation) {
  DesignInputs in;
  in.freeboard = 0.5;
  in.design_volume = 2.0;
  in.storage_factor = 1.5;
  DesignResults r;
  r.max_principal_tension = 1e6;
  r.max_principal_compression = 5e6;
  r.base_normal = {10e3};
  r.base_shear = {1e3};
  r.base_moment = {500.0};
  r.base_width = 0.5;
  r.wall_height = 1.0;
  r.wall_base_level = 0.0;
  r.highest_rock_at_wall = 0.8;   // + 0.5 freeboard = 1.3 m against 1.0 m
  r.rocks_passed = 0;
  r.retained_volume = 3.6;        // against 2.0 x 1.5 = 3.0
  const auto code = make_design_code("nbr11682");
  EXPECT_EQ(code->name(), "ABNT NBR 11682");
  const std::vector<Check> c = code->checks(in, r);
  EXPECT_NEAR(find(c, "height").demand, 1.3, 1e-12);
  EXPECT_NEAR(find(c, "height").utilization, 1.3, 1e-12);
  EXPECT_FALSE(find(c, "height").pass);
  EXPECT_TRUE(find(c, "rocks passed").pass);
  EXPECT_NEAR(find(c, "accumulation").demand, 3.0, 1e-12);
  EXPECT_NEAR(find(c, "accumulation").utilization, 3.0 / 3.6, 1e-12);
  // Overturning 10e3 * 0.25 / 500 = 5 >= 2 (default, marked unconfirmed); sliding
  // 0.6 * 10e3 / 1e3 = 6 >= 1.5.
  EXPECT_NEAR(find(c, "overturning").capacity, 5.0, 1e-12);
  EXPECT_TRUE(find(c, "overturning").unconfirmed);
  EXPECT_NEAR(find(c, "sliding").capacity, 6.0, 1e-12);
  in.factor_overturning = 6.0;   // the designer's own factor: no longer the unconfirmed default
  const Check ot = find(code->checks(in, r), "overturning");
  EXPECT_FALSE(ot.unconfirmed);
  EXPECT_FALSE(ot.pass);
  r.rocks_passed = 2;
  EXPECT_FALSE(find(code->checks(in, r), "rocks passed").pass);
}

TEST(design_codes, Uni11211DesignEnergyByHand) {
  DesignInputs in;
  in.design_block_volume = 0.1;      // m3
  in.block_unit_weight = 26e3;       // N/m3
  in.gamma_vol = 1.1;
  in.gamma_gamma = 1.0;
  in.gamma_tr = 1.1;
  in.gamma_dp = 1.1;
  in.wall_energy_capacity = 30e3;    // J
  in.freeboard = 0.2;                // below f_min: 0.5 m is used
  DesignResults r;
  r.speed_95 = 10.0;
  r.base_normal = {1.0};
  r.base_shear = {0.0};
  r.base_moment = {0.0};
  r.wall_height = 2.0;
  r.highest_rock_at_wall = 1.0;
  const std::vector<Check> c = make_design_code("uni11211-4")->checks(in, r);
  // m_d = 0.1 * 26000 * 1.1 / 9.81 = 291.54 kg; v_d = 10 * 1.1 * 1.1 = 12.1 m/s;
  // E_d = 0.5 * 291.54 * 12.1^2 = 21342 J.
  const double e_d = 0.5 * (0.1 * 26e3 * 1.1 / 9.81) * 12.1 * 12.1;
  EXPECT_NEAR(find(c, "design energy").demand, e_d, 1e-9 * e_d);
  EXPECT_TRUE(find(c, "design energy").pass);
  EXPECT_NEAR(find(c, "height").demand, 1.5, 1e-12);
}

TEST(design_codes, TheSceneLoaderAcceptsExactlyTheTableClasses) {
  const std::vector<std::string> names = concrete_class_names();
  ASSERT_EQ(names.size(), std::size(kConcreteClasses));
  for (std::size_t k = 0; k < names.size(); ++k) EXPECT_EQ(names[k], kConcreteClasses[k]);
}

TEST(design_codes, UnknownNamesListTheAllowedOnes) {
  try {
    (void)make_design_code("eurocode7");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("allowed nbr11682, uni11211-4"), std::string::npos);
  }
  try {
    (void)concrete_class("C32/40");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("C20/25, C25/30, C30/37"), std::string::npos);
  }
  EXPECT_EQ(risk_from_name("medium"), Risk::medium);
  EXPECT_THROW(risk_from_name("moderate"), InputError);
}

}  // namespace
}  // namespace iw::standards

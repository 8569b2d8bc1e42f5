// The one-page explanation of each check (explain_checks): the remedies against hand figures.
// A section's width for a given edge stress from beam theory, the base friction that holds a
// block's Coulomb slide under one impulse to the allowed slide (v0^2 / (2 mu g) = s), and the
// wall height the highest rock point and the freeboard need.
#include "workflows/design.h"

#include "core/stability/rigid_block.h"

#include <gtest/gtest.h>

#include <string>

namespace iw {
namespace {

const CheckExplanation& of(const std::vector<CheckExplanation>& e, const std::string& name) {
  for (const auto& x : e)
    if (x.name == name) return x;
  throw std::runtime_error("no explanation for " + name);
}

TEST(check_explanation, TheTensionRemedyIsTheWidthWhoseEdgeStressIsTheStrength) {
  DesignOutcome d;
  d.inputs.gamma_c = 1.4;
  standards::DesignResults& r = d.results;
  r.section_computed = true;
  r.section_name = "base";
  r.base_width = 0.5;
  // M = f B^2 t / 6 with B = 2 m, t = 1 m and N = 0: the edge tension is f at B = 2 m.
  const double f = 1.45e6;
  r.section_tension_moment = f * 4.0 / 6.0;
  r.section_tension = 6.0 * r.section_tension_moment / (0.5 * 0.5);
  d.checks.push_back(standards::make_check("concrete tension", r.section_tension, f, "Pa", ""));
  const std::vector<CheckExplanation> e = explain_checks(CoupledRunResult{}, d);
  EXPECT_NE(of(e, "concrete tension").remedy.find("a base 2 m wide"), std::string::npos)
      << of(e, "concrete tension").remedy;
  EXPECT_NE(of(e, "concrete tension").governing.find("M = 967 kN m/m"), std::string::npos)
      << of(e, "concrete tension").governing;
}

TEST(check_explanation, TheSlidingRemedyIsTheFrictionThatStopsTheBlockInTime) {
  DesignOutcome d;
  StabilityDetail& st = d.stability;
  st.block.mass = 1000.0;
  st.block.xc = 0.25;
  st.block.yc = 0.5;
  st.block.inertia_c = 100.0;
  st.block.x_left = 0.0;
  st.block.x_right = 0.5;
  st.base_friction = 0.6;
  st.impact_computed = true;
  CoupledRunResult run;
  // 1000 N s on 1000 kg: v0 = 1 m/s; within 0.025 m it needs mu = 1 / (2 g 0.025) = 2.04.
  run.wall_load = single_impulse(1000.0, 0.5, 1e-6, 1e-4, 1.0);   // friction in the pulse: 2e-5
  const double slide = coulomb_sliding(st.block, run.wall_load, 0.6).max_displacement;
  EXPECT_NEAR(slide, 1.0 / (2.0 * 0.6 * 9.81), 1e-3);
  d.checks.push_back(standards::make_check("sliding (impact)", slide, 0.025, "m", ""));
  const std::vector<CheckExplanation> e = explain_checks(run, d);
  EXPECT_NE(of(e, "sliding (impact)").remedy.find("mu >= 2.04"), std::string::npos)
      << of(e, "sliding (impact)").remedy;
}

TEST(check_explanation, TheHeightRemedyIsTheHighestRockPointAndTheFreeboard) {
  DesignOutcome d;
  d.inputs.freeboard = 0.5;
  d.results.wall_base_level = 0.2;
  d.results.wall_height = 1.0;
  d.results.highest_rock_at_wall = 1.83;
  d.checks.push_back(standards::make_check("height", 2.13, 1.0, "m", ""));
  d.checks.push_back(standards::make_check("accumulation", 3.0, 4.0, "m3/m", ""));
  const std::vector<CheckExplanation> e = explain_checks(CoupledRunResult{}, d);
  EXPECT_NE(of(e, "height").remedy.find("A wall 2.13 m high"), std::string::npos)
      << of(e, "height").remedy;
  EXPECT_NE(of(e, "accumulation").remedy.find("Passes"), std::string::npos);
}

}  // namespace
}  // namespace iw

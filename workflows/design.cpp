// The design step (see design.h).
#include "workflows/design.h"

#include "workflows/pipeline.h"
#include "core/fem/elements.h"
#include "core/fem/stress.h"
#include "core/sim/fe_analysis.h"

#include "core/error.h"
#include "core/results/results_reader.h"
#include "core/io/scene_loader.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>

namespace iw {

namespace {

std::string fmt(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace


std::vector<SingularCorner> singular_corners(const Scene& scene, const FeMesh& mesh) {
  const auto n = static_cast<std::size_t>(mesh.n_nodes());
  std::vector<std::string> support_of(n);   // the first support holding each node
  for (const SupportSpec& s : scene.supports) {
    if (!s.fix_x && !s.fix_y) continue;
    std::vector<int> nodes;
    if (const auto it = mesh.node_sets.find(s.set); it != mesh.node_sets.end()) {
      nodes = it->second;
    } else if (const auto e = mesh.edge_sets.find(s.set); e != mesh.edge_sets.end()) {
      for (Eigen::Index i = 0; i < e->second.size(); ++i) nodes.push_back(e->second.data()[i]);
    }
    for (int v : nodes)
      if (v >= 0 && static_cast<std::size_t>(v) < n &&
          support_of[static_cast<std::size_t>(v)].empty())
        support_of[static_cast<std::size_t>(v)] = s.set;
  }
  const Eigen::MatrixXi edges = boundary_edges(mesh);
  std::vector<int> in(n, -1), out(n, -1);   // the boundary edge ending / starting at a node
  for (Eigen::Index r = 0; r < edges.rows(); ++r) {
    out[static_cast<std::size_t>(edges(r, 0))] = static_cast<int>(r);
    in[static_cast<std::size_t>(edges(r, 1))] = static_cast<int>(r);
  }
  auto supported = [&](int r) {
    for (Eigen::Index c = 0; c < edges.cols(); ++c)
      if (support_of[static_cast<std::size_t>(edges(r, c))].empty()) return false;
    return true;
  };
  std::vector<SingularCorner> corners;
  for (std::size_t v = 0; v < n; ++v) {
    if (in[v] < 0 || out[v] < 0) continue;
    const bool a = supported(in[v]), b = supported(out[v]);
    std::string where;
    if (a != b) {
      where = "an end of the support on '" + support_of[v] + "'";
    } else if (!a && !support_of[v].empty()) {
      where = "a point support on '" + support_of[v] + "'";
    } else if (!a) {
      const Eigen::Vector2d p = mesh.nodes.row(static_cast<Eigen::Index>(v)).transpose();
      const Eigen::Vector2d d1 = p - mesh.nodes.row(edges(in[v], 0)).transpose();
      const Eigen::Vector2d d2 = mesh.nodes.row(edges(out[v], 1)).transpose() - p;
      // The body lies on the left of the boundary: a right turn is a re-entrant corner.
      const double cross = d1.x() * d2.y() - d1.y() * d2.x();
      if (cross < -std::sin(std::numbers::pi / 180.0) * d1.norm() * d2.norm())
        where = "a re-entrant corner";
    }
    if (where.empty()) continue;
    for (const auto& [name, set] : mesh.node_sets)
      if (set.size() == 1 && set.front() == static_cast<int>(v)) {
        where.append(" (").append(name).append(")");
        break;
      }
    corners.push_back({static_cast<int>(v), where});
  }
  return corners;
}

std::vector<int> nodes_one_element_away(const Scene& scene, const FeMesh& mesh, int node) {
  const std::vector<SingularCorner> corners = singular_corners(scene, mesh);
  std::vector<int> near;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    bool touches = false;
    for (int c = 0; c < mesh.nodes_per_element(); ++c)
      touches = touches || mesh.elements(e, c) == node;
    if (!touches) continue;
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.elements(e, c);
      const bool corner = std::any_of(corners.begin(), corners.end(),
                                      [v](const SingularCorner& k) { return k.node == v; });
      if (v != node && !corner && std::find(near.begin(), near.end(), v) == near.end())
        near.push_back(v);
    }
  }
  const Eigen::Vector2d p = mesh.nodes.row(node).transpose();
  auto distance = [&](int v) { return (mesh.nodes.row(v).transpose() - p).norm(); };
  std::sort(near.begin(), near.end(), [&](int a, int b) {
    return distance(a) < distance(b) || (distance(a) == distance(b) && a < b);
  });
  return near;
}

standards::DesignInputs design_inputs(const Scene& scene) {
  const DesignSpec& d = scene.design;
  standards::DesignInputs in;
  in.code = d.code;
  in.risk_life = standards::risk_from_name(d.risk_life);
  in.risk_property = standards::risk_from_name(d.risk_property);
  in.concrete = d.concrete;
  in.gamma_c = d.gamma_c;
  in.base_friction = d.base_friction;
  // A wall on a frictional base: the checks take the base's own mu, the one the run had.
  for (const SupportSpec& s : scene.supports)
    if (s.frictional) in.base_friction = s.friction;
  in.factor_overturning = d.factor_overturning;
  in.factor_sliding = d.factor_sliding;
  in.freeboard = d.freeboard;
  in.design_volume = d.design_volume;
  in.storage_factor = d.storage_factor;
  in.service_life_years = d.service_life_years;
  in.design_block_volume = d.block_volume;
  in.block_unit_weight = d.unit_weight;
  in.gamma_dp = d.gamma_dp;
  in.gamma_vol = d.gamma_vol;
  in.gamma_gamma = d.gamma_gamma;
  in.gamma_tr = d.gamma_tr;
  in.wall_energy_capacity = d.energy_capacity;
  in.allowed_slide = d.allowed_slide;
  in.allowed_rotation = d.allowed_rotation;
  in.bearing_capacity = d.bearing_capacity;
  in.factor_bearing = d.factor_bearing;
  return in;
}

namespace {

/// design_results without the stability figures (add_stability adds them).
standards::DesignResults results_without_stability(const Scene& scene, const FeMesh& mesh,
                                                   const CoupledRunResult& run) {
  standards::DesignResults r;
  r.max_principal_tension = std::max(0.0, run.max_tension);
  r.max_principal_compression = std::max(0.0, run.max_compression);
  for (const SingularCorner& c : singular_corners(scene, mesh)) {
    r.tension_at_corner = r.tension_at_corner || c.node == run.max_tension_node;
    r.compression_at_corner = r.compression_at_corner || c.node == run.max_compression_node;
  }
  const SectionHistory* base = nullptr;
  std::string base_set;
  for (std::size_t k = 0; k < run.fe.sections.size(); ++k)
    if (!base || run.fe.sections[k].name == "base") {
      base = &run.fe.sections[k];
      base_set = scene.output.sections[k].set;
    }
  if (!base)
    throw InputError(scene.source_path + ": design: the stability checks need the base "
                     "resultants: add [[output.sections]] with set = \"base\"");
  r.base_normal = base->normal;
  r.base_shear = base->shear;
  r.base_moment = base->moment;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0;
  const auto nodes = mesh.node_sets.find(base_set);
  if (nodes == mesh.node_sets.end() || nodes->second.empty())
    throw InputError(scene.source_path + ": design: the base section's set '" + base_set +
                     "' has no nodes");
  for (int n : nodes->second) {
    x0 = std::min(x0, mesh.nodes(n, 0));
    x1 = std::max(x1, mesh.nodes(n, 0));
  }
  r.base_width = x1 - x0;
  // The concrete checks' stresses: the base section's N and M over a linear distribution
  // (docs/design-checks.md, "Concrete stresses"), N > 0 compression, at both edges.
  const double thickness = single_fe_body(scene).thickness;
  const double area = r.base_width * thickness;
  const double modulus = r.base_width * r.base_width * thickness / 6.0;
  if (area > 0.0) {
    r.section_computed = true;
    r.section_name = base->name;
    r.section_thickness = thickness;
    for (std::size_t k = 0; k < base->t.size() && k < base->normal.size() &&
                            k < base->moment.size(); ++k) {
      const double n = base->normal[k] / area, m = std::abs(base->moment[k]) / modulus;
      if (m - n > r.section_tension) {
        r.section_tension = m - n;
        r.section_tension_time = base->t[k];
        r.section_tension_normal = base->normal[k];
        r.section_tension_moment = base->moment[k];
      }
      if (n + m > r.section_compression) {
        r.section_compression = n + m;
        r.section_compression_time = base->t[k];
        r.section_compression_normal = base->normal[k];
        r.section_compression_moment = base->moment[k];
      }
    }
  }
  r.wall_base_level = mesh.nodes.col(1).minCoeff();
  r.wall_height = mesh.nodes.col(1).maxCoeff() - r.wall_base_level;
  r.highest_rock_at_wall = std::isfinite(run.highest_at_wall) ? run.highest_at_wall
                                                               : r.wall_base_level;
  r.rocks_passed = run.passed;
  r.retained_volume = run.retained_volume;
  r.speed_95 = run.speed_95_at_wall;
  return r;
}

}  // namespace

standards::DesignResults design_results(const Scene& scene, const FeMesh& mesh,
                                        const CoupledRunResult& run) {
  standards::DesignResults r = results_without_stability(scene, mesh, run);
  add_stability(r, stability_detail(scene, mesh, run));
  return r;
}

void add_stability(standards::DesignResults& r, const StabilityDetail& st) {
  r.static_cases.clear();
  auto add_case = [&](const std::string& name, const ResultantLoad& l, const StaticStability& s,
                      const std::string& note) {
    standards::StaticCase c;
    c.name = name;
    c.thrust_x = l.fx;
    c.thrust_y = l.fy;
    c.fs_overturning = s.fs_overturning;
    c.fs_sliding = s.fs_sliding;
    c.eccentricity = s.eccentricity;
    c.q_max = s.q_max;
    c.note = note;
    r.static_cases.push_back(c);
  };
  add_case("rocks at rest", st.rest_load, st.rest,
           "the rocks' load on the wall averaged over the last " + fmt(st.rest_window, 2) +
               " s of the run (Rankine for the pile's " + fmt(st.pile_height, 2) + " m: " +
               fmt(st.rankine_rest / 1e3, 2) + " kN)");
  if (st.design_case)
    add_case("design volume", st.design_load, st.design,
             "Rankine's thrust of a level fill of " + fmt(st.design_bulk_volume, 2) +
                 " m3/m, " + fmt(st.design_height, 2) + " m high at the wall" +
                 (st.design_overtops ? " (the fill would overtop the wall)" : ""));
  r.impact = standards::ImpactResponse{};
  r.impact.computed = st.impact_computed;
  r.impact.note = st.impact_note;
  if (st.impact_computed) {
    r.impact.slide_max = st.slide.max_displacement;
    r.impact.rotation_max = st.rock.max_rotation;
    r.impact.fs_overturning = rocking_impulse_factor(st.rock);
    // The corner that governs: the one whose rotation comes nearer its own tipping angle.
    const bool right_governs =
        st.rock.overturned ? st.rock.max_right >= st.rock.max_left
                           : st.rock.max_right / st.rock.alpha_right >=
                                 st.rock.max_left / st.rock.alpha_left;
    r.impact.tipping_angle = right_governs ? st.rock.alpha_right : st.rock.alpha_left;
    if (st.rock.truncated)
      r.impact.note = "a burst of landings outran the rocking integrator's step guard in one "
                      "load row: the rest of that row was skipped";
    r.impact.overturned = st.rock.overturned;
  }
  if (st.run_base && st.impact_computed) {
    // The run's own motion on its frictional base governs; the rigid block's figures go to
    // the notes. Overturning: the same energy factor, from the run's largest tilts against the
    // block's tipping angles (docs/design-checks.md, "Stability").
    r.impact.from_run = true;
    r.impact.rigid_slide = r.impact.slide_max;
    r.impact.rigid_rotation = r.impact.rotation_max;
    r.impact.run_uplift = st.run_uplift_max;
    r.impact.run_slide_final = st.run_slide_final;
    r.impact.slide_max = st.run_slide_max;
    r.impact.rotation_max = std::max(st.run_tilt_right, st.run_tilt_left);
    RockingResponse run_rock = st.rock;
    run_rock.max_right = st.run_tilt_right;
    run_rock.max_left = st.run_tilt_left;
    run_rock.max_rotation = r.impact.rotation_max;
    run_rock.overturned = st.run_tilt_right >= st.rock.alpha_right ||
                          st.run_tilt_left >= st.rock.alpha_left;
    r.impact.overturned = run_rock.overturned;
    r.impact.fs_overturning = rocking_impulse_factor(run_rock);
    const bool right_governs =
        st.run_tilt_right / st.rock.alpha_right >= st.run_tilt_left / st.rock.alpha_left;
    r.impact.tipping_angle = right_governs ? st.rock.alpha_right : st.rock.alpha_left;
    r.impact.computed = true;
  }
}

std::vector<CornerMeshCheck> corner_mesh_checks(const Scene& scene, const FeMesh& mesh,
                                                const std::vector<int>& nodes,
                                                std::string* why_not) {
  std::vector<CornerMeshCheck> out;
  std::vector<SingularCorner> corners;
  for (const SingularCorner& c : singular_corners(scene, mesh))
    if (std::find(nodes.begin(), nodes.end(), c.node) != nodes.end()) corners.push_back(c);
  if (corners.empty()) return out;
  auto refuse = [&](const std::string& why) {
    if (why_not) *why_not = why;
    return std::vector<CornerMeshCheck>{};
  };
  const GeometrySpec& g = single_fe_body(scene).geometry;
  if (g.type == GeometryType::msh_file) return refuse("the wall's mesh is read from a file");
  if (mesh.edge_sets.count("impact_face") == 0) return refuse("the wall has no impact face");

  // The static companion scene: supports kept, 1 MPa on the impact face, nothing else.
  Scene s = scene;
  s.static_analysis.enabled = true;
  s.transient.enabled = false;
  s.modal.enabled = false;
  s.damping.enabled = false;
  s.output = OutputSpec{};
  s.loads.clear();
  LoadSpec face;
  face.type = LoadType::edge_pressure;
  face.set = "impact_face";
  face.pressure = 1e6;
  s.loads.push_back(face);
  auto nodal_von_mises = [&](const FeAnalysis& a) {
    const Eigen::VectorXd u = a.model().solve_static(a.load_at(0.0));
    return Eigen::VectorXd(recover_stress(a.model(), u).von_mises_nodal);
  };
  Scene fine_scene = s;
  GeometrySpec& fg = fine_scene.bodies.front().geometry;
  if (fg.element_size > 0.0) fg.element_size *= 0.5;
  else fg.element_count *= 4;
  const FeMesh fine = mesh_scene_body(fine_scene);
  const Eigen::VectorXd vm_coarse = nodal_von_mises(FeAnalysis(s, mesh));
  const FeAnalysis fine_analysis(s, fine);
  const Eigen::VectorXd vm_fine = nodal_von_mises(fine_analysis);
  auto nearest = [](const FeMesh& m, const Eigen::Vector2d& p) {
    int best = 0;
    for (int i = 1; i < m.n_nodes(); ++i)
      if ((m.nodes.row(i).transpose() - p).squaredNorm() <
          (m.nodes.row(best).transpose() - p).squaredNorm())
        best = i;
    return best;
  };
  auto at_point = [&](const Eigen::Vector2d& p) {
    std::array<double, 2> r{};
    const int e = fine_analysis.model().locate(p, &r);
    if (e < 0) return vm_fine(nearest(fine, p));
    Eigen::VectorXd n;
    Eigen::MatrixXd dn;
    shape_functions(fine.order, r[0], r[1], n, dn);
    double v = 0.0;
    for (Eigen::Index k = 0; k < n.size(); ++k) v += n(k) * vm_fine(fine.elements(e, k));
    return v;
  };
  for (const SingularCorner& c : corners) {
    CornerMeshCheck m;
    m.node = c.node;
    m.where = c.where;
    m.elements_coarse = mesh.n_elements();
    m.elements_fine = fine.n_elements();
    const Eigen::Vector2d at = mesh.nodes.row(c.node).transpose();
    m.corner_coarse = vm_coarse(c.node);
    m.corner_fine = vm_fine(nearest(fine, at));
    const std::vector<int> near = nodes_one_element_away(scene, mesh, c.node);
    if (!near.empty()) {
      m.inside = mesh.nodes.row(near.front()).transpose();
      m.inside_coarse = vm_coarse(near.front());
      m.inside_fine = at_point(m.inside);
    }
    out.push_back(m);
  }
  return out;
}

namespace {

/// The rocks come from the left of the wall when their sources' and discs' mean x lies left of
/// the wall's centre.
bool rocks_from_left(const Scene& scene, const RigidBlock& b) {
  double sum = 0.0;
  int n = 0;
  for (const RockSourceSpec& src : scene.dem.sources)
    for (const Eigen::Vector2d& p : src.polygon) {
      sum += p.x();
      ++n;
    }
  for (const DiscSpec& d : scene.dem.discs) {
    sum += d.position.x();
    ++n;
  }
  return n == 0 || sum / n < 0.5 * (b.x_left + b.x_right);
}

/// The highest DEM boundary point above x (the ground and slope profile); -inf off every
/// boundary's x-extent.
double ground_at(const Scene& scene, double x) {
  double y = -std::numeric_limits<double>::infinity();
  for (const BoundarySpec& bd : scene.dem.boundaries) {
    const std::size_t n = bd.points.size();
    for (std::size_t k = 0; k + 1 < n + (bd.closed ? 1 : 0); ++k) {
      const Eigen::Vector2d& a = bd.points[k];
      const Eigen::Vector2d& c = bd.points[(k + 1) % n];
      const double lo = std::min(a.x(), c.x()), hi = std::max(a.x(), c.x());
      if (x < lo || x > hi || hi - lo <= 0.0) continue;
      y = std::max(y, a.y() + (c.y() - a.y()) * (x - a.x()) / (c.x() - a.x()));
    }
  }
  return y;
}

/// Volume per metre [m^2] of a level fill to y_base + h against the wall's back at x_back,
/// on the uphill side (`dir` = -1 when uphill is to the left), bounded by the ground.
double fill_area(const Scene& scene, double x_back, int dir, double y_level) {
  const double dx = 0.005;
  double area = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = x_back + dir * (k + 0.5) * dx;
    const double g = ground_at(scene, x);
    if (!std::isfinite(g) || g >= y_level) break;
    area += (y_level - g) * dx;
  }
  return area;
}

const RockMaterialSpec* rock_material(const Scene& scene) {
  std::string name;
  if (!scene.dem.sources.empty()) name = scene.dem.sources.front().material;
  else if (!scene.dem.discs.empty()) name = scene.dem.discs.front().material;
  for (const RockMaterialSpec& m : scene.dem.materials)
    if (m.name == name) return &m;
  return scene.dem.materials.empty() ? nullptr : &scene.dem.materials.front();
}

double wall_gravity(const Scene& scene) {
  for (const LoadSpec& l : scene.loads)
    if (l.type == LoadType::gravity) return l.acceleration.norm();
  return scene.gravity ? scene.gravity->norm() : 9.81;
}

}  // namespace

StabilityDetail stability_detail(const Scene& scene, const FeMesh& mesh,
                                 const CoupledRunResult& run) {
  StabilityDetail st;
  const BodySpec& body = single_fe_body(scene);
  double density = 0.0;
  for (const MaterialSpec& m : scene.materials)
    if (m.name == body.material) density = m.density;
  const double g = wall_gravity(scene);
  st.block = rigid_block_of(mesh, density, body.thickness, g);
  const RigidBlock& b = st.block;
  const double wall_height = mesh.nodes.col(1).maxCoeff() - b.y_base;
  // On a frictional base the run's own friction is the base's (the [design] value is unused).
  const SupportSpec* base = nullptr;
  for (const SupportSpec& s : scene.supports)
    if (s.frictional) base = &s;
  const double mu = base ? base->friction : scene.design.base_friction;
  st.base_friction = mu;

  // The rocks at rest at the end of the run.
  const double reached = run.wall_load.size() ? run.wall_load.t_end.back() : 0.0;
  st.rest_window = std::min(0.1, 0.1 * reached);
  st.rest_load = mean_load_at_end(run.wall_load, st.rest_window, &st.rest_spread);
  st.rest = static_stability(b, st.rest_load, mu);

  // Rankine beside it: phi from the rocks' friction, the pile's height at the wall's back.
  const bool from_left = rocks_from_left(scene, b);
  const int dir = from_left ? -1 : 1;   // toward uphill
  const double x_back = from_left ? b.x_left : b.x_right;
  const RockMaterialSpec* rock = rock_material(scene);
  st.friction_angle = std::atan(rock ? rock->mu : 0.5);
  st.ka = (1.0 - std::sin(st.friction_angle)) / (1.0 + std::sin(st.friction_angle));
  st.unit_weight = (rock ? rock->rho : 2600.0) * g * st.solid_fraction;
  if (!run.snapshots.empty()) {
    const CoupledSnapshot& last = run.snapshots.back();
    double top = b.y_base;
    for (std::size_t i = 0; i < last.x.size(); ++i) {
      const double along = dir * (last.x[i] - x_back);   // > 0 uphill of the back
      if (along <= 0.5 * wall_height && along >= -b.base_width())
        top = std::max(top, last.y[i] + last.radius[i]);
    }
    st.pile_height = std::clamp(top - b.y_base, 0.0, wall_height);
  }
  const double t = b.thickness;
  st.rankine_rest = 0.5 * st.ka * st.unit_weight * st.pile_height * st.pile_height * t;

  // The design volume as a level fill against the wall (Rankine's thrust on it).
  const DesignSpec& ds = scene.design;
  st.design_bulk_volume = ds.design_volume * ds.storage_factor;
  // The fill needs ground beside the wall's back (a DEM boundary under it).
  const bool ground_beside = std::isfinite(ground_at(scene, x_back + dir * 0.0025));
  if (st.design_bulk_volume > 0.0 && ground_beside) {
    st.design_case = true;
    const double at_top = fill_area(scene, x_back, dir, b.y_base + wall_height);
    if (at_top <= st.design_bulk_volume) {
      st.design_overtops = true;
      st.design_height = wall_height;
    } else {
      double lo = 0.0, hi = wall_height;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (fill_area(scene, x_back, dir, b.y_base + mid) < st.design_bulk_volume ? lo : hi) = mid;
      }
      st.design_height = 0.5 * (lo + hi);
    }
    const double h = st.design_height;
    const double thrust = 0.5 * st.ka * st.unit_weight * h * h * t;
    st.design_load.fx = -dir * thrust;   // pushes downhill
    st.design_load.y_fx = (b.y_base + h / 3.0) * st.design_load.fx;
    st.design = static_stability(b, st.design_load, mu);
  }

  // The impacts: the whole load history on the rigid block.
  if (run.wall_load.size() == 0) {
    st.impact_note = "the run holds no wall load history (results of an older impactwall)";
  } else {
    st.impact_computed = true;
    st.slide = coulomb_sliding(b, run.wall_load, mu);
    st.rock = housner_rocking(b, run.wall_load);
  }
  if (base && run.fe.base_motion && !run.fe.base_motion->t.empty()) {
    const BaseMotionHistory& m = *run.fe.base_motion;
    st.run_base = true;
    for (std::size_t i = 0; i < m.t.size(); ++i) {
      const double slide = m.slide[i] - m.slide.front();
      const double tilt = m.rotation[i] - m.rotation.front();
      st.run_slide_max = std::max(st.run_slide_max, std::abs(slide));
      st.run_tilt_right = std::max(st.run_tilt_right, tilt);
      st.run_tilt_left = std::max(st.run_tilt_left, -tilt);
      st.run_uplift_max = std::max(st.run_uplift_max, m.uplift[i]);
    }
    st.run_slide_final = m.slide.back() - m.slide.front();
  }
  return st;
}

DesignOutcome evaluate_design(const Scene& scene, const FeMesh& mesh, const CoupledRunResult& run) {
  DesignOutcome d;
  d.inputs = design_inputs(scene);
  d.stability = stability_detail(scene, mesh, run);
  d.results = results_without_stability(scene, mesh, run);
  add_stability(d.results, d.stability);
  const auto code = standards::make_design_code(d.inputs.code);
  d.code_id = d.inputs.code;
  d.code_name = code->name();
  d.max_tension = run.max_tension;
  d.max_tension_time = run.max_tension_time;
  d.max_tension_node = run.max_tension_node;
  d.max_compression = run.max_compression;
  d.max_compression_time = run.max_compression_time;
  d.max_compression_node = run.max_compression_node;
  d.corner_mesh = corner_mesh_checks(scene, mesh, {run.max_tension_node, run.max_compression_node},
                                     &d.corner_mesh_not_measured);
  d.checks = code->checks(d.inputs, d.results);
  set_verdict(d);
  return d;
}

void set_verdict(DesignOutcome& d) {
  d.pass = true;
  for (const auto& c : d.checks) {
    d.pass = d.pass && c.pass;
    if (d.governing.empty() || c.utilization > d.governing_utilization) {
      d.governing = c.name;
      d.governing_utilization = c.utilization;
    }
  }
}

namespace {

using nlohmann::json;

/// A number, or null where it is not finite (JSON has no inf or NaN).
json finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

/// design.stability: the block, the pile at rest, Rankine's thrust, the design volume, the
/// impacts and the frictional base.
json stability_json(const StabilityDetail& st) {
  auto stat = [](const ResultantLoad& l, const StaticStability& s) {
    return json{{"thrust_x_N", l.fx},
                {"thrust_y_N", l.fy},
                {"toe_x_m", s.x_toe},
                {"normal_N", s.normal},
                {"resisting_moment_Nm", s.resisting},
                {"overturning_moment_Nm", s.overturning},
                {"fs_overturning", finite(s.fs_overturning)},
                {"fs_sliding", finite(s.fs_sliding)},
                {"eccentricity_m", finite(s.eccentricity)},
                {"q_max_Pa", finite(s.q_max)},
                {"q_min_Pa", finite(s.q_min)}};
  };
  json stability = {
      {"block",
       {{"mass_kg", st.block.mass},
        {"weight_N", st.block.weight()},
        {"centroid_m", {st.block.xc, st.block.yc}},
        {"inertia_centroid_kgm2", st.block.inertia_c},
        {"base_m", {st.block.x_left, st.block.x_right}},
        {"base_level_m", st.block.y_base}}},
      {"rest", stat(st.rest_load, st.rest)},
      {"rankine",
       {{"friction_angle_deg", st.friction_angle * 180.0 / std::numbers::pi},
        {"ka", st.ka},
        {"solid_fraction", st.solid_fraction},
        {"unit_weight_N_per_m3", st.unit_weight},
        {"pile_height_m", st.pile_height},
        {"thrust_N", st.rankine_rest}}}};
  stability["rest"]["window_s"] = st.rest_window;
  stability["rest"]["thrust_x_spread_N"] = st.rest_spread;
  if (st.design_case) {
    stability["design_volume"] = stat(st.design_load, st.design);
    stability["design_volume"]["bulk_volume_m3"] = st.design_bulk_volume;
    stability["design_volume"]["height_m"] = st.design_height;
    stability["design_volume"]["overtops"] = st.design_overtops;
  }
  if (st.impact_computed) {
    stability["impact"] = {
        {"slide_max_m", st.slide.max_displacement},
        {"slide_final_m", st.slide.final_displacement},
        {"slide_velocity_max_mps", st.slide.max_velocity},
        {"first_slip_s", st.slide.first_slip},
        {"rotation_max_rad", st.rock.max_rotation},
        {"rotation_max_about_rad", {st.rock.max_left, st.rock.max_right}},
        {"fs_overturning_impulse", finite(rocking_impulse_factor(st.rock))},
        {"truncated", st.rock.truncated},
        {"rotation_time_s", st.rock.time_of_max},
        {"first_uplift_s", st.rock.first_uplift},
        {"landings", st.rock.impacts},
        {"overturned", st.rock.overturned},
        {"overturned_at_s", st.rock.overturned_at},
        {"tipping_angle_rad", {st.rock.alpha_left, st.rock.alpha_right}},
        {"uplift_moment_Nm", {st.rock.uplift_left, st.rock.uplift_right}}};
  } else {
    stability["impact"] = {{"not_computed", st.impact_note}};
  }
  if (st.run_base)
    stability["frictional_base"] = {{"base_friction", st.base_friction},
                                    {"slide_max_m", st.run_slide_max},
                                    {"slide_final_m", st.run_slide_final},
                                    {"tilt_max_rad", {st.run_tilt_left, st.run_tilt_right}},
                                    {"uplift_max", st.run_uplift_max},
                                    {"checked", st.impact_computed}};
  return stability;
}

/// design.ensemble: the checks on the ensemble's 95th percentiles.
json ensemble_json(const DesignEnsemble& e) {
  json rows = json::array();
  for (const DesignEnsembleCheck& c : e.checks)
    rows.push_back({{"name", c.name},
                    {"demand", finite(c.demand)},
                    {"capacity", finite(c.capacity)},
                    {"utilization", finite(c.utilization)},
                    {"pass", c.pass},
                    {"utilization_ci",
                     {c.utilization_low ? finite(*c.utilization_low) : json(nullptr),
                      c.utilization_high ? finite(*c.utilization_high) : json(nullptr)}}});
  return {
      {"samples", e.samples},
      {"finished", e.finished},
      {"failed", e.failed},
      {"seed", e.seed},
      {"varied", e.varied},
      {"wall_time_s", e.wall_time_s},
      {"method", "the design code's checks on the 95th percentiles (nearest rank) of the "
                 "finished samples; utilization_ci: the checks at the order statistics that "
                 "bound the 95th percentile with 95 % confidence (null: too few samples)"},
      {"ranks", {{"p95", e.rank_p95}, {"low", e.rank_low}, {"high", e.rank_high}}},
      {"coverage", e.coverage},
      {"verdict", e.pass ? "pass" : "fail"},
      {"governing", e.governing},
      {"governing_utilization", finite(e.governing_utilization)},
      {"checks", rows}};
}

/// design.sensitivity.wall_replay: the wall alone under the run's own rock loads.
json replay_json(const WallReplay& w) {
    json checks = json::array();
  for (std::size_t c = 0; c < w.checks.size(); ++c) {
    json change = json::array();
    for (int axis = 0; axis < 2; ++axis) {
      const std::optional<double> x = w.change(axis, c);
      change.push_back(x ? finite(*x) : json(nullptr));
    }
    checks.push_back({{"name", w.checks[c]},
                      {"run", c < w.run.size() ? finite(w.run[c]) : json(nullptr)},
                      {"dt_half", c < w.dt_half.size() ? finite(w.dt_half[c]) : json(nullptr)},
                      {"h_half", c < w.h_half.size() ? finite(w.h_half[c]) : json(nullptr)},
                      {"change", change}});
  }
  return {{"status", w.status},
            {"message", w.message},
            {"wall_time_s", w.wall_time_s},
            {"method", "the run's rock load on the wall, FE step by FE step, applied one way "
                       "to the same wall at DT/2 and to the wall with h/2 at DT/2 (shared "
                       "by the shape functions at the coarse nodes); the concrete checks "
                       "compared at the run's record instants; change: |DT/2 - run| / |run|, "
                       "|h/2 - DT/2| / |DT/2|"},
            {"checks", checks}};
}

/// design.sensitivity: each check in the run and the reruns, and the wall replay.
json sensitivity_json(const DesignSensitivity& sv) {
  json variants = json::array();
  for (const SensitivityVariant& v : sv.variants)
    variants.push_back({{"name", v.name},
                        {"overrides", v.overrides},
                        {"status", v.status},
                        {"message", v.message},
                        {"steps", v.steps},
                        {"wall_time_s", v.wall_time_s}});
  json rows = json::array();
  for (std::size_t c = 0; c < sv.checks.size(); ++c) {
    json values = json::array();
    for (const SensitivityVariant& v : sv.variants)
      values.push_back(c < v.values.size() ? finite(v.values[c]) : json(nullptr));
    json change = json::array();
    for (int axis = 0; axis < 3; ++axis) {
      const std::optional<double> x = sv.change(axis, c);
      change.push_back(x ? finite(*x) : json(nullptr));
    }
    rows.push_back({{"name", sv.checks[c]},
                    {"quantity", sv.quantity[c]},
                    {"run", finite(sv.run[c])},
                    {"variants", values},
                    {"change", change},
                    {"converged", sv.converged(c)}});
  }
  json sampling = json::array();
  for (double x : sv.sampling) sampling.push_back(finite(x));
  const json replay = sv.replay ? replay_json(*sv.replay) : json(nullptr);
  return {
      {"ensemble_samples", sv.ensemble_samples},
      {"sampling", sampling},
      {"tolerance", sv.tolerance},
      {"wall_time_s", sv.wall_time_s},
      {"run_wall_time_s", sv.run_wall_time_s},
      {"method", std::string(sv.ensemble_samples > 0
                                 ? "on the 95th percentiles of ensembles of the same rock "
                                   "paths (the same packing seeds): "
                                 : "on one rock path: ") +
                 "each check's value (its utilization, or its demand where the capacity is 0) "
                 "rerun with DT halved, then also the element size halved, then instead k_n "
                 "doubled; change: |DT/2 - run| / |run|, |h/2 - DT/2| / |DT/2|, "
                 "|2 k_n - DT/2| / |DT/2| (null: a rerun did not finish or the value left 0)"},
      {"variants", variants},
      {"checks", rows},
      {"wall_replay", replay}};
}

}  // namespace

void add_design_to_summary(const std::string& summary_path, const DesignOutcome& d) {
  using nlohmann::json;
  json j;
  {
    std::ifstream in(summary_path);
    if (!in) throw InputError(summary_path + ": cannot read");
    in >> j;
  }
  json checks = json::array();
  for (const auto& c : d.checks)
    checks.push_back({{"name", c.name},
                      {"demand", finite(c.demand)},
                      {"capacity", finite(c.capacity)},
                      {"utilization", finite(c.utilization)},
                      {"pass", c.pass},
                      {"unit", c.unit},
                      {"clause", c.clause},
                      {"unconfirmed", c.unconfirmed},
                      {"note", c.note}});
  j["design"] = {{"code", d.code_id},
                 {"code_name", d.code_name},
                 {"verdict", d.pass ? "pass" : "fail"},
                 {"governing", d.governing},
                 {"governing_utilization", finite(d.governing_utilization)},
                 {"risk_life", standards::risk_name(d.inputs.risk_life)},
                 {"risk_property", standards::risk_name(d.inputs.risk_property)},
                 {"concrete", d.inputs.concrete},
                 {"gamma_c", d.inputs.gamma_c},
                 {"service_life_years", d.inputs.service_life_years},
                 {"peak_stress",
                  {{"tension_Pa", d.max_tension},
                   {"tension_time_s", d.max_tension_time},
                   {"tension_node", d.max_tension_node},
                   {"compression_Pa", d.max_compression},
                   {"compression_time_s", d.max_compression_time},
                   {"compression_node", d.max_compression_node}}},
                 {"checks", checks}};
  if (d.results.section_computed)
    j["design"]["section_stress"] = {{"section", d.results.section_name},
                                     {"tension_Pa", d.results.section_tension},
                                     {"tension_time_s", d.results.section_tension_time},
                                     {"compression_Pa", d.results.section_compression},
                                     {"compression_time_s", d.results.section_compression_time}};
  json corners = json::array();
  for (const CornerMeshCheck& c : d.corner_mesh)
    corners.push_back({{"node", c.node},
                       {"where", c.where},
                       {"elements", {c.elements_coarse, c.elements_fine}},
                       {"corner_von_mises_Pa", {c.corner_coarse, c.corner_fine}},
                       {"inside_x_m", c.inside.x()},
                       {"inside_y_m", c.inside.y()},
                       {"inside_von_mises_Pa", {c.inside_coarse, c.inside_fine}}});
  j["design"]["corner_mesh_check"] = corners;
  j["design"]["stability"] = stability_json(d.stability);
  if (d.ensemble) j["design"]["ensemble"] = ensemble_json(*d.ensemble);
  if (d.sensitivity) j["design"]["sensitivity"] = sensitivity_json(*d.sensitivity);
  const std::string tmp = summary_path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(summary_path + ": cannot write");
    out << j.dump(2) << "\n";
  }
  if (std::rename(tmp.c_str(), summary_path.c_str()) != 0)
    throw InputError(summary_path + ": cannot rename the temporary file into place");
}

void write_probe_csv(const std::string& path, const CoupledRunResult& run) {
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out.precision(9);
  out << "probe,node,x_m,y_m,t_s,sigma_xx_Pa,sigma_yy_Pa,sigma_xy_Pa,von_mises_Pa\n";
  for (const auto& p : run.fe.probes)
    for (std::size_t k = 0; k < p.t.size(); ++k)
      out << p.name << ',' << p.node << ',' << p.position.x() << ',' << p.position.y() << ','
          << p.t[k] << ',' << p.sigma_xx[k] << ',' << p.sigma_yy[k] << ',' << p.sigma_xy[k] << ','
          << p.von_mises[k] << '\n';
  for (std::size_t q = 0; q < run.critical.size(); ++q) {
    const NodeHistory& h = run.critical[q];
    for (std::size_t k = 0; k < h.t.size(); ++k)
      out << "critical_" << q + 1 << ',' << h.node << ',' << h.position.x() << ','
          << h.position.y() << ',' << h.t[k] << ',' << h.sigma_xx[k] << ',' << h.sigma_yy[k]
          << ',' << h.sigma_xy[k] << ',' << h.von_mises[k] << '\n';
  }
  if (!out) throw InputError(path + ": write failed");
}

namespace {

/// summary.json, read by dotted key paths; a missing key is an InputError naming it.
class SummaryJson {
 public:
  explicit SummaryJson(const std::string& path) : path_(path) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": not found (the folder holds no finished run)");
    try {
      in >> root_;
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path + ": not valid JSON (damaged?): " + e.what());
    }
  }
  bool has(const std::string& key) const { return find(key) != nullptr; }
  const nlohmann::json& at(const std::string& key) const {
    const nlohmann::json* j = find(key);
    if (!j)
      throw InputError(path_ + ": `" + key + "` is missing (written by an older impactwall, or "
                       "not by `impactwall design`: rerun `impactwall design`)");
    return *j;
  }
  double number(const std::string& key) const {
    const nlohmann::json& j = at(key);
    // Non-finite values are stored as null (JSON has no infinity): the writers use -inf for
    // "never happened" (e.g. no rock at the wall).
    if (j.is_null()) return -std::numeric_limits<double>::infinity();
    if (!j.is_number()) throw InputError(path_ + ": `" + key + "` is not a number");
    return j.get<double>();
  }
  long integer(const std::string& key) const {
    const nlohmann::json& j = at(key);
    if (!j.is_number_integer()) throw InputError(path_ + ": `" + key + "` is not an integer");
    return j.get<long>();
  }
  std::string text(const std::string& key) const {
    const nlohmann::json& j = at(key);
    if (!j.is_string()) throw InputError(path_ + ": `" + key + "` is not a string");
    return j.get<std::string>();
  }
  std::vector<std::string> texts(const std::string& key) const {
    const nlohmann::json& j = at(key);
    std::vector<std::string> out;
    if (!j.is_array()) throw InputError(path_ + ": `" + key + "` is not a list");
    for (const auto& v : j) {
      if (!v.is_string()) throw InputError(path_ + ": `" + key + "` holds a non-string");
      out.push_back(v.get<std::string>());
    }
    return out;
  }

 private:
  const nlohmann::json* find(const std::string& key) const {
    const nlohmann::json* j = &root_;
    std::size_t start = 0;
    while (start <= key.size()) {
      const std::size_t end = std::min(key.find('.', start), key.size());
      const std::string part = key.substr(start, end - start);
      if (!j->is_object() || !j->contains(part)) return nullptr;
      j = &(*j)[part];
      start = end + 1;
    }
    return j;
  }
  std::string path_;
  nlohmann::json root_;
};

}  // namespace

namespace {

/// design.ensemble as summary.json stores it.
DesignEnsemble stored_ensemble(const SummaryJson& sum) {
  DesignEnsemble e;
  e.samples = static_cast<int>(sum.integer("design.ensemble.samples"));
  e.finished = static_cast<int>(sum.integer("design.ensemble.finished"));
  e.failed = static_cast<int>(sum.integer("design.ensemble.failed"));
  e.seed = static_cast<std::uint64_t>(sum.integer("design.ensemble.seed"));
  e.varied = sum.texts("design.ensemble.varied");
  e.wall_time_s = sum.number("design.ensemble.wall_time_s");
  e.rank_p95 = static_cast<int>(sum.integer("design.ensemble.ranks.p95"));
  e.rank_low = static_cast<int>(sum.integer("design.ensemble.ranks.low"));
  e.rank_high = static_cast<int>(sum.integer("design.ensemble.ranks.high"));
  e.coverage = sum.number("design.ensemble.coverage");
  e.pass = sum.text("design.ensemble.verdict") == "pass";
  e.governing = sum.text("design.ensemble.governing");
  e.governing_utilization = sum.number("design.ensemble.governing_utilization");
  // Infinite utilizations are stored as null (read back as -inf by number()): +inf here.
  auto value = [](const nlohmann::json& v) {
    return v.is_null() ? std::numeric_limits<double>::infinity() : v.get<double>();
  };
  for (const nlohmann::json& c : sum.at("design.ensemble.checks")) {
    DesignEnsembleCheck k;
    k.name = c.at("name").get<std::string>();
    k.demand = value(c.at("demand"));
    k.capacity = value(c.at("capacity"));
    k.utilization = value(c.at("utilization"));
    k.pass = c.at("pass").get<bool>();
    const nlohmann::json& ci = c.at("utilization_ci");
    if (!ci.at(0).is_null()) k.utilization_low = ci.at(0).get<double>();
    if (!ci.at(1).is_null()) k.utilization_high = ci.at(1).get<double>();
    e.checks.push_back(k);
  }
  if (std::isinf(e.governing_utilization)) e.governing_utilization = -e.governing_utilization;
  return e;
}

/// design.sensitivity as summary.json stores it.
DesignSensitivity stored_sensitivity(const SummaryJson& sum) {
  DesignSensitivity sv;
  sv.tolerance = sum.number("design.sensitivity.tolerance");
  sv.wall_time_s = sum.number("design.sensitivity.wall_time_s");
  sv.run_wall_time_s = sum.number("design.sensitivity.run_wall_time_s");
  if (sum.has("design.sensitivity.ensemble_samples"))
    sv.ensemble_samples = static_cast<int>(sum.number("design.sensitivity.ensemble_samples"));
  if (sum.has("design.sensitivity.sampling"))
    for (const nlohmann::json& x : sum.at("design.sensitivity.sampling"))
      sv.sampling.push_back(x.is_null() ? std::numeric_limits<double>::quiet_NaN()
                                        : x.get<double>());
  auto value = [](const nlohmann::json& v) {
    return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
  };
  for (const nlohmann::json& v : sum.at("design.sensitivity.variants")) {
    SensitivityVariant var;
    var.name = v.at("name").get<std::string>();
    var.overrides = v.at("overrides").get<std::vector<std::string>>();
    var.status = v.at("status").get<std::string>();
    var.message = v.at("message").get<std::string>();
    var.steps = v.at("steps").get<long>();
    var.wall_time_s = v.at("wall_time_s").get<double>();
    sv.variants.push_back(var);
  }
  for (const nlohmann::json& c : sum.at("design.sensitivity.checks")) {
    sv.checks.push_back(c.at("name").get<std::string>());
    sv.quantity.push_back(c.at("quantity").get<std::string>());
    sv.run.push_back(value(c.at("run")));
    const nlohmann::json& values = c.at("variants");
    for (std::size_t k = 0; k < sv.variants.size() && k < values.size(); ++k)
      if (sv.variants[k].status == "ok") sv.variants[k].values.push_back(value(values.at(k)));
  }
  if (sum.has("design.sensitivity.wall_replay") &&
      !sum.at("design.sensitivity.wall_replay").is_null()) {
    const nlohmann::json& w = sum.at("design.sensitivity.wall_replay");
    WallReplay r;
    r.status = w.at("status").get<std::string>();
    r.message = w.at("message").get<std::string>();
    r.wall_time_s = w.at("wall_time_s").get<double>();
    for (const nlohmann::json& c : w.at("checks")) {
      r.checks.push_back(c.at("name").get<std::string>());
      r.run.push_back(value(c.at("run")));
      r.dt_half.push_back(value(c.at("dt_half")));
      r.h_half.push_back(value(c.at("h_half")));
    }
    sv.replay = r;
  }
  return sv;
}

/// The run's totals from summary.json: its effects, warnings, duration, steps and wall time,
/// and whether it was stopped early.
void stored_run_totals(const SummaryJson& sum, StoredDesignRun& out) {
  CoupledRunResult& r = out.run;
  FeRunResult& fe = r.fe;
  DemRunResult& dem = r.dem;
  r.effects = fe.effects = sum.texts("effects");
  r.warnings = sum.texts("warnings");
  fe.duration = sum.number("run.duration_s");
  fe.dt = sum.number("run.dt_s");
  fe.steps = sum.integer("run.steps");
  r.wall_time_s = fe.wall_time_s = dem.wall_time_s = sum.number("run.wall_time_s");
  fe.max_relative_energy_error = sum.number("energy.fe_relative_balance_error");
  // A run stopped early (run.cancelled = true) covers [0, run.time_reached_s] only; older
  // summaries without these keys are complete runs.
  if (sum.has("run.cancelled")) {
    const nlohmann::json& c = sum.at("run.cancelled");
    if (!c.is_boolean()) throw InputError(out.summary_path + ": `run.cancelled` is not true/false");
    r.cancelled = c.get<bool>();
  }
  r.time_reached = sum.has("run.time_reached_s") ? sum.number("run.time_reached_s") : fe.duration;
}

/// The DEM's figures from summary.json: the rocks, the step, the stiffness and the energies.
void stored_dem(const SummaryJson& sum, DemRunResult& dem) {
  dem.discs_initial = static_cast<int>(sum.integer("discs.count"));
  dem.discs_removed = static_cast<int>(sum.integer("discs.removed"));
  dem.max_speed = sum.number("discs.max_speed_mps");
  dem.dt = sum.number("dem.dt_s");
  dem.dt_critical = sum.number("dem.dt_critical_s");
  dem.steps = sum.integer("dem.steps");
  dem.normal_stiffness = sum.number("dem.normal_stiffness_N_per_m");
  dem.stiffness_auto = sum.at("dem.stiffness_auto").get<bool>();
  dem.max_relative_energy_error = sum.number("energy.dem_relative_balance_error");
  dem.initial_energy = sum.number("dem.energy_J.initial");
  DemEnergy& e = dem.final_energy;
  e.kinetic = sum.number("dem.energy_J.kinetic");
  e.potential = sum.number("dem.energy_J.potential");
  e.spring_normal = sum.number("dem.energy_J.spring_normal");
  e.spring_tangential = sum.number("dem.energy_J.spring_tangential");
  e.damping_normal = sum.number("dem.energy_J.damping_normal");
  e.damping_tangential = sum.number("dem.energy_J.damping_tangential");
  e.friction = sum.number("dem.energy_J.friction");
  e.rolling = sum.number("dem.energy_J.rolling");
  e.drag = sum.number("dem.energy_J.drag");
  e.removed = sum.number("dem.energy_J.removed");
  e.transferred = sum.number("dem.energy_J.transferred_to_fe");
}

/// The coupling's figures, the rocks at the wall and the peak stresses from summary.json.
void stored_coupling(const SummaryJson& sum, StoredDesignRun& out) {
  CoupledRunResult& r = out.run;
  DemRunResult& dem = r.dem;
  r.mode = sum.text("coupling.mode");
  r.pinballs = static_cast<int>(sum.integer("coupling.pinballs"));
  r.substeps = static_cast<int>(sum.integer("coupling.substeps"));
  r.fe_dt = sum.number("coupling.fe_dt_s");
  r.dem_dt = sum.number("coupling.dem_dt_s");
  const auto& radius = sum.at("coupling.pinball_radius_m");
  if (!radius.is_array() || radius.size() != 2)
    throw InputError(out.summary_path + ": `coupling.pinball_radius_m` is not [min, max]");
  r.pinball_radius_min =
      radius[0].is_null() ? std::numeric_limits<double>::infinity() : radius[0].get<double>();
  r.pinball_radius_max = radius[1].get<double>();
  r.node_mass_min = sum.number("coupling.node_mass_min_kg");
  r.staggered_limit = sum.number("coupling.staggered_limit_s");
  r.max_relative_energy_error = sum.number("coupling.max_relative_balance_error");
  r.transferred = sum.number("coupling.work_on_fe_J");
  r.received = sum.number("coupling.work_received_by_fe_J");
  // The coupled driver's DEM duration: its FE steps times DT.
  dem.duration = static_cast<double>(r.fe.steps) * r.fe_dt;

  r.retained = static_cast<int>(sum.integer("discs.retained"));
  r.passed = static_cast<int>(sum.integer("discs.passed"));
  r.highest_at_wall = sum.number("discs.highest_point_at_wall_m");
  r.retained_volume = sum.number("discs.retained_volume_m3");
  r.rocks_at_wall = static_cast<int>(sum.integer("discs.at_wall"));
  r.speed_95_at_wall = sum.number("discs.speed_95_at_wall_mps");
  r.max_speed_at_wall = sum.number("discs.max_speed_at_wall_mps");
  r.max_tension = sum.number("design.peak_stress.tension_Pa");
  r.max_tension_time = sum.number("design.peak_stress.tension_time_s");
  r.max_tension_node = static_cast<int>(sum.integer("design.peak_stress.tension_node"));
  r.max_compression = sum.number("design.peak_stress.compression_Pa");
  r.max_compression_time = sum.number("design.peak_stress.compression_time_s");
  r.max_compression_node = static_cast<int>(sum.integer("design.peak_stress.compression_node"));
}

/// The histories from results.h5: the probes and sections in the scene's order, and the
/// critical nodes summary.json names.
void stored_histories(const SummaryJson& sum, const StoredResults& h5, StoredDesignRun& out) {
  CoupledRunResult& r = out.run;
  FeRunResult& fe = r.fe;
  // Probes and sections in the scene's order (the file lists them by name).
  for (const ProbeSpec& spec : out.scene.output.probes) {
    const ProbeHistory* p = h5.probe(spec.name);
    if (!p) throw InputError(out.results_path + ": /probes/" + spec.name + " is missing");
    fe.probes.push_back(*p);
    const std::string key = "probes." + spec.name;
    if (sum.has(key)) {
      fe.probes.back().max_von_mises = sum.number(key + ".max_von_mises_Pa");
      fe.probes.back().time_of_max = sum.number(key + ".time_of_max_s");
    }
  }
  for (const SectionSpec& spec : out.scene.output.sections) {
    const SectionHistory* s = h5.section(spec.name);
    if (!s) throw InputError(out.results_path + ": /sections/" + spec.name + " is missing");
    fe.sections.push_back(*s);
  }
  const nlohmann::json& critical = sum.at("critical_nodes");
  if (!critical.is_array())
    throw InputError(out.summary_path + ": `critical_nodes` is not a list");
  for (std::size_t q = 0; q < critical.size(); ++q) {
    const std::string key = "critical_nodes[" + std::to_string(q) + "]";
    if (!critical[q].contains("name") || !critical[q]["name"].is_string())
      throw InputError(out.summary_path + ": `" + key + ".name` is missing");
    const std::string name = critical[q]["name"].get<std::string>();
    const ProbeHistory* p = h5.probe(name);
    if (!p) throw InputError(out.results_path + ": /probes/" + name + " is missing");
    NodeHistory h;
    h.node = p->node;
    h.position = p->position;
    h.max_von_mises = critical[q].value("max_von_mises_Pa", p->max_von_mises);
    h.time_of_max = critical[q].value("time_of_max_s", p->time_of_max);
    h.t = p->t;
    h.sigma_xx = p->sigma_xx;
    h.sigma_yy = p->sigma_yy;
    h.sigma_xy = p->sigma_xy;
    h.von_mises = p->von_mises;
    r.critical.push_back(std::move(h));
  }
}

/// The run's figures (CoupledRunResult) from summary.json, with the histories from results.h5.
void stored_run(const SummaryJson& sum, const StoredResults& h5, StoredDesignRun& out) {
  stored_run_totals(sum, out);
  stored_dem(sum, out.run.dem);
  stored_coupling(sum, out);
  stored_histories(sum, h5, out);
  CoupledRunResult& r = out.run;
  r.snapshots = coupled_snapshots(h5);
  if (h5.wall_load) r.wall_load = *h5.wall_load;
  if (h5.base_motion) r.fe.base_motion = *h5.base_motion;
}

StoredDesignRun load_design_run_checked(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir + ": no such folder (give the output folder of `impactwall design`)");
  StoredDesignRun out;
  out.results_path = (fs::path(dir) / "results.h5").string();
  out.summary_path = (fs::path(dir) / "summary.json").string();
  const StoredResults h5 = read_results(out.results_path);
  const SummaryJson sum(out.summary_path);
  if (h5.mesh.n_nodes() == 0 || !h5.has_discs)
    throw InputError(
        out.results_path + ": not a coupled run (FE wall and rocks): it has no " +
        (h5.mesh.n_nodes() == 0 ? "FE mesh (/mesh/nodes is empty)" : "discs (/discs)") +
        "; `impactwall report` rebuilds the report of `impactwall design`");
  if (!sum.has("coupling"))
    throw InputError(out.summary_path + ": no `coupling` block: not a coupled run");
  if (!sum.has("design"))
    throw InputError(out.summary_path + ": no `design` block: written by `impactwall run`, not "
                     "`impactwall design`");
  if (sum.text("scene.sha256") != h5.meta.scene_sha256)
    throw InputError(out.summary_path + ": scene.sha256 differs from /meta@scene_sha256 of " +
                     out.results_path + ": the two files come from different runs");

  // The scene as the run had it: the stored text with the stored overrides.
  // Relative paths in the scene (a .msh file) against the scene's folder at run time (files of
  // older versions lack /meta@scene_dir: the stored path's folder then).
  const std::string base = !h5.meta.scene_dir.empty()
                               ? h5.meta.scene_dir
                               : fs::path(h5.meta.scene_path).parent_path().string();
  out.scene = load_scene_text(h5.meta.scene_text, h5.meta.scene_path, sum.texts("scene.overrides"),
                              base.empty() ? "." : base);
  if (out.scene.sha256 != h5.meta.scene_sha256)
    throw InputError(out.results_path + ": /meta/scene_text with summary.json's overrides does "
                     "not hash to /meta@scene_sha256 (the file was altered)");
  out.mesh = h5.mesh;
  out.program_version = h5.meta.program_version;
  out.created = h5.created;
  out.stored_verdict = sum.text("design.verdict");
  out.stored_governing = sum.text("design.governing");
  if (sum.has("design.ensemble")) out.ensemble = stored_ensemble(sum);
  if (sum.has("design.sensitivity")) out.sensitivity = stored_sensitivity(sum);
  stored_run(sum, h5, out);
  return out;
}

}  // namespace

StoredDesignRun load_design_run(const std::string& dir) {
  try {
    return load_design_run_checked(dir);
  } catch (const nlohmann::json::exception& e) {
    // A value of the wrong kind somewhere in summary.json.
    throw InputError((std::filesystem::path(dir) / "summary.json").string() +
                     ": unexpected content: " + e.what());
  }
}

}  // namespace iw

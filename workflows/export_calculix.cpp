// The CalculiX deck of a run (see export_calculix.h; the deck and its checks: docs/calculix.md).
#include "workflows/export_calculix.h"

#include "core/error.h"
#include "core/fem/fe_model.h"
#include "core/io/scene_loader.h"
#include "core/sim/fe_analysis.h"
#include "core/time/time_function.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace iw {
namespace {

// A real for a data line: the shortest text that reads back as the same double when it fits
// in the 20 characters CalculiX reads of a field, else 14 significant digits (13 after the
// point in the exponent form: a relative rounding of 5e-14 at most).
std::string num(double v) {
  if (v == 0.0) return "0.";
  char buffer[64];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  std::string s(buffer, r.ptr);
  if (s.size() > 20) {
    std::snprintf(buffer, sizeof buffer, "%.13e", v);
    s = buffer;
  }
  if (s.find_first_of(".eE") == std::string::npos) s += ".";
  return s;
}

// A time on a data line: 14 significant digits (a step time of 1 s to 1e-14 s; fits the 20
// characters).
std::string tnum(double t) {
  if (t == 0.0) return "0.";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.14g", t);
  std::string s = buffer;
  if (s.find_first_of(".eE") == std::string::npos) s += ".";
  return s;
}

// A number in a note: six significant digits.
std::string short_num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// CalculiX names: at most 80 characters; letters, digits and '_' keep them safe in every card.
std::string ccx_name(const std::string& prefix, const std::string& name) {
  std::string out = prefix;
  for (char c : name)
    out += (std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_') ? c : '_';
  if (out.size() > 80) out.resize(80);
  return out;
}

// 1-based ids, ten to a line (CalculiX takes up to 16 entries on a set's data line).
void write_ids(std::ostringstream& out, const std::vector<int>& ids0) {
  for (std::size_t i = 0; i < ids0.size(); ++i) {
    out << ids0[i] + 1;
    out << ((i + 1) % 10 == 0 || i + 1 == ids0.size() ? "\n" : ", ");
  }
}

void write_table(std::ostringstream& out, const std::string& name,
                 const std::vector<AmplitudePoint>& table) {
  out << "*AMPLITUDE, NAME=" << name << "\n";
  // Two pairs to a line keeps every line well under CalculiX's 132 characters.
  for (std::size_t i = 0; i < table.size(); ++i) {
    out << tnum(table[i].t) << ", " << num(table[i].a);
    out << (i % 2 == 1 || i + 1 == table.size() ? "\n" : ", ");
  }
}

const char* plane_word(PlaneModel p) { return p == PlaneModel::strain ? "strain" : "stress"; }

// The run folder's scene: /meta/scene_text with summary.json's overrides, checked against
// /meta@scene_sha256 (the same reconstruction as `impactwall report`, workflows/design.cpp).
Scene stored_scene(const StoredResults& h5, const std::string& summary_path) {
  namespace fs = std::filesystem;
  std::vector<std::string> overrides;
  std::ifstream in(summary_path);
  if (!in)
    throw InputError(summary_path + ": missing (the run folder's summary.json names the scene's "
                     "--set overrides); give the output folder of `impactwall run`");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& o : j.at("scene").at("overrides")) overrides.push_back(o.get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(summary_path + ": cannot read scene.overrides: " + e.what());
  }
  const std::string base = !h5.meta.scene_dir.empty()
                               ? h5.meta.scene_dir
                               : fs::path(h5.meta.scene_path).parent_path().string();
  Scene scene = load_scene_text(h5.meta.scene_text, h5.meta.scene_path, overrides,
                                base.empty() ? "." : base);
  if (scene.sha256 != h5.meta.scene_sha256)
    throw InputError(h5.path + ": /meta/scene_text with the overrides of " + summary_path +
                     " does not hash to /meta@scene_sha256 (the two files come from different "
                     "runs, or one was altered)");
  return scene;
}

struct SceneLoad {
  Eigen::VectorXd force;   // full nodal vector at factor 1 [N] (the scene's thickness)
  TimeFunction time;
  bool constant = false;   // time function of type constant
  bool as_gravity = false; // written as *DLOAD GRAV (the body's only gravity load)
  Eigen::Vector2d acceleration = Eigen::Vector2d::Zero();
};

}  // namespace

std::vector<AmplitudePoint> interval_mean_table(const std::vector<double>& t_start,
                                                const std::vector<double>& t_end,
                                                const std::vector<double>& mean, double origin) {
  std::vector<AmplitudePoint> all;
  const std::size_t n = mean.size();
  if (n == 0) return all;
  all.reserve(n + 2);
  all.push_back({t_start.front() - origin, mean.front()});
  for (std::size_t r = 0; r < n; ++r)
    all.push_back({0.5 * (t_start[r] + t_end[r]) - origin, mean[r]});
  all.push_back({t_end.back() - origin, mean.back()});
  // Drop the points on the line of their neighbours when all three values are equal.
  std::vector<AmplitudePoint> kept;
  kept.reserve(all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool inner = i > 0 && i + 1 < all.size();
    if (inner && all[i].a == all[i - 1].a && all[i].a == all[i + 1].a) continue;
    kept.push_back(all[i]);
  }
  return kept;
}

double table_integral(const std::vector<AmplitudePoint>& table, double a, double b) {
  if (table.empty() || !(b > a)) return 0.0;
  // Held constant beyond the ends, linear between points.
  auto value = [&](double t) {
    if (t <= table.front().t) return table.front().a;
    if (t >= table.back().t) return table.back().a;
    const auto it = std::upper_bound(table.begin(), table.end(), t,
                                     [](double x, const AmplitudePoint& p) { return x < p.t; });
    const AmplitudePoint& q = *it;
    const AmplitudePoint& p = *(it - 1);
    return p.a + (q.a - p.a) * (t - p.t) / (q.t - p.t);
  };
  std::vector<double> knots{a};
  for (const AmplitudePoint& p : table)
    if (p.t > a && p.t < b) knots.push_back(p.t);
  knots.push_back(b);
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k)
    sum += 0.5 * (value(knots[k]) + value(knots[k + 1])) * (knots[k + 1] - knots[k]);
  return sum;
}

namespace {

// What the deck is made of: the scene's body and material, the element chosen, and the
// material constants and damping written (the values every section of the deck reads).
struct DeckSetup {
  const Scene& scene;
  const StoredResults& results;
  const CalculixOptions& options;
  const FeMesh& mesh;
  const BodySpec& body;
  const MaterialSpec& material;
  const StoredInterfaceLoads* il = nullptr;   // the recorded interface load, if any
  bool t6 = false;             // a T6 mesh
  bool tied = false;           // --exact: each T3 as a six-node element, mid nodes tied
  bool as_strain = false;      // --exact on plane stress: written as plane strain
  bool plane_strain = false;   // the deck's elements are plane strain
  double deck_e = 0.0, deck_nu = 0.0;
  double damping_a0 = 0.0, damping_a1 = 0.0;
  bool damped = false;
};

// The rows of the interface load (or of the FE steps) the transient step covers.
struct LoadWindow {
  std::size_t r0 = 0, r1 = 0;   // rows exported: [r0, r1)
  std::vector<double> row_start, row_end;
};

// The nodal loads per DOF: a constant part and, where anything varies, a series per row.
struct NodalLoads {
  std::vector<double> constant;
  std::map<int, std::vector<double>> varying;   // DOF -> its total load on rows r0 .. r1-1
  std::set<int> interface_dofs;                 // the DOFs the interface load reaches
};

// The mid-edge nodes of --exact: one per mesh edge (0-based ids from n on), in element order.
struct MidNodes {
  std::map<std::pair<int, int>, int> of_edge;
  std::vector<std::array<int, 3>> of_element;   // mid nodes of edges 0-1, 1-2, 2-0
  // (id, edge) by id.
  std::vector<std::pair<int, std::pair<int, int>>> by_id() const {
    std::vector<std::pair<int, std::pair<int, int>>> mids;
    for (const auto& [edge, id] : of_edge) mids.push_back({id, edge});
    std::sort(mids.begin(), mids.end());
    return mids;
  }
};

// The runs the deck cannot represent: an empty mesh, several bodies, --exact on T6, a missing
// interface load or transient, a bad plane-stress section, a frictional base.
void check_exportable(const Scene& scene, const StoredResults& results,
                      const CalculixOptions& options) {
  const FeMesh& mesh = results.mesh;
  if (mesh.n_nodes() == 0)
    throw InputError(results.path + ": /mesh is empty (a DEM-only run): there is no FE wall "
                     "to export");
  if (scene.bodies.size() != 1)
    throw InputError(scene.source_path + ": bodies: the export writes one FE body, the scene "
                     "has " + std::to_string(scene.bodies.size()));
  if (options.exact && mesh.order == 2)
    throw InputError("export: --exact is for T3 meshes: a T6 mesh is written as CPE6 / CPS6, "
                     "whose mass CalculiX integrates with three points in the plane, inexact for "
                     "T6 (docs/calculix.md); export it without --exact");
  const bool has_il = static_cast<bool>(results.interface_loads);
  // A coupled run needs its recorded interface load; an FE-only one has its scene loads only.
  if (!options.static_step && !has_il && results.has_discs)
    throw InputError(results.path + ": no /interface_loads: the run did not record the load the "
                     "rocks put on the wall; rerun it with `--set output.interface_loads=true` "
                     "(or export its static load case with --static)");
  if (!options.static_step && !has_il && !scene.transient.enabled)
    throw InputError(results.path + ": the run has no transient (and no rocks): export its "
                     "static load case with --static");
  if (!(options.plane_stress_thickness > 0.0))
    throw InputError("export: the plane-stress section must be > 0 m");
  for (std::size_t i = 0; i < scene.supports.size(); ++i)
    if (scene.supports[i].frictional)
      throw InputError(scene.source_path + ": supports[" + std::to_string(i) +
                       "]: the wall stands on a frictional base; the CalculiX export writes fixed "
                       "supports only (its unilateral friction has no *BOUNDARY equivalent)");
}

// The Rayleigh damping the run had: the [damping] table's, or the material's damping_ratio at
// the supported body's first two modes (as FeAnalysis sets it).
void set_damping(const Elastic2D& mat, DeckSetup& d) {
  if (d.scene.damping.enabled) {
    d.damping_a0 = d.scene.damping.a0;
    d.damping_a1 = d.scene.damping.a1;
  } else if (!d.options.static_step) {
    FeModel supported(d.mesh, mat, d.body.mass);
    for (const SupportSpec& s : d.scene.supports)
      supported.fix_nodes(supported.node_set(s.set), s.fix_x, s.fix_y);
    if (const auto md = material_rayleigh(d.scene, supported)) {
      d.damping_a0 = md->a0;
      d.damping_a1 = md->a1;
    }
  }
  d.damped = d.damping_a0 != 0.0 || d.damping_a1 != 0.0;
}

// The scene's loads: nodal vectors as impactwall builds them.
std::vector<SceneLoad> scene_loads(const Scene& scene, const FeModel& model) {
  std::vector<SceneLoad> loads;
  int gravity_loads = 0;
  for (const LoadSpec& l : scene.loads) gravity_loads += l.type == LoadType::gravity ? 1 : 0;
  for (std::size_t i = 0; i < scene.loads.size(); ++i) {
    const LoadSpec& l = scene.loads[i];
    SceneLoad s{Eigen::VectorXd(), TimeFunction(l.time), l.time.type == TimeFunctionType::constant,
                false, l.acceleration};
    switch (l.type) {
      case LoadType::point:
        if (l.at) {
          s.force = model.point_load_at(*l.at, l.force);
        } else {
          const std::vector<int>& nodes = model.node_set(l.set);
          if (nodes.size() != 1)
            throw InputError(scene.source_path + ": loads[" + std::to_string(i) + "]: set '" +
                             l.set + "' must hold one node");
          s.force = model.point_load_at_node(nodes.front(), l.force);
        }
        break;
      case LoadType::edge_pressure:
        s.force = model.edge_pressure(l.set, l.pressure);
        break;
      case LoadType::gravity:
        // The body's one gravity load as CalculiX's own body force (*DLOAD GRAV); several are
        // summed into the nodal loads (one GRAV card per element set would replace another).
        s.as_gravity = gravity_loads == 1;
        s.force = model.gravity(l.acceleration);
        break;
    }
    loads.push_back(std::move(s));
  }
  return loads;
}

// The interface load's window: the rows the transient step covers, and the step's increment,
// start and duration (in `deck`).
LoadWindow load_window(const DeckSetup& d, const std::vector<SceneLoad>& loads,
                       CalculixDeck& deck) {
  const Scene& scene = d.scene;
  const StoredInterfaceLoads* il = d.il;
  LoadWindow w;
  if (!d.options.static_step && il == nullptr) {
    // FE only: the scene's loads over the FE steps of the transient (FeAnalysis's count).
    deck.dt = scene.transient.dt;
    deck.increments =
        static_cast<long>(std::ceil(scene.transient.duration / deck.dt - 1e-9));
    deck.duration = static_cast<double>(deck.increments) * deck.dt;
    for (long k = 0; k < deck.increments; ++k) {
      w.row_start.push_back(static_cast<double>(k) * deck.dt);
      w.row_end.push_back(static_cast<double>(k + 1) * deck.dt);
    }
  } else if (!d.options.static_step) {
    const Eigen::Index rows = il->force.rows();
    if (rows == 0)
      throw InputError(d.results.path + ": /interface_loads has no rows (the run stopped before "
                       "its first FE step)");
    Eigen::Index first = -1;
    for (Eigen::Index r = 0; r < rows && first < 0; ++r)
      if ((il->force.row(r).array() != 0.0).any()) first = r;
    if (first < 0)
      throw InputError(d.results.path + ": /interface_loads is zero over the whole run (no rock "
                       "touched the wall in [0, " + num(il->t_end.back()) + "] s): nothing to "
                       "check; run longer or aim a rock at the wall");
    // The wall rests until the first interface load when it has no loads of its own, or starts
    // in equilibrium under loads that do not change (FeAnalysis skips those steps, the state
    // being the equilibrium itself): the step may start there, in the same state.
    bool constant_loads = true;
    for (const SceneLoad& s : loads) constant_loads = constant_loads && s.constant;
    const bool rests = scene.loads.empty() || (scene.transient.static_start && constant_loads);
    w.r0 = (rests && !d.options.from_zero) ? static_cast<std::size_t>(first) : 0;
    w.r1 = static_cast<std::size_t>(rows);
    deck.dt = il->dt;
    deck.origin = il->t_start[w.r0];
    deck.duration = il->t_end[w.r1 - 1] - deck.origin;
    deck.increments = std::lround(deck.duration / deck.dt);
    w.row_start.assign(il->t_start.begin() + static_cast<std::ptrdiff_t>(w.r0),
                       il->t_start.begin() + static_cast<std::ptrdiff_t>(w.r1));
    w.row_end.assign(il->t_end.begin() + static_cast<std::ptrdiff_t>(w.r0),
                     il->t_end.begin() + static_cast<std::ptrdiff_t>(w.r1));
  }
  return w;
}

// CalculiX's increment as K of the run's FE steps: the load's table does not depend on it,
// and the average acceleration rule is unconditionally stable (its period error on a mode
// of frequency omega is about (omega K DT)^2 / 12). K must divide the step's FE steps: a
// step past the record's end would hold the table's last value there (an impulse the run
// did not have), one short of it would drop the record's tail.
void apply_increment_steps(const CalculixOptions& options, CalculixDeck& deck) {
  if (options.static_step || options.increment_steps <= 1) return;
  const long k = options.increment_steps;
  if (deck.increments % k != 0) {
    long below = k;
    while (deck.increments % below != 0) --below;
    throw InputError("export: --increment-steps " + std::to_string(k) + " does not divide the " +
                     std::to_string(deck.increments) + " FE steps of the deck's step; " +
                     std::to_string(below) + " is the nearest below that does");
  }
  deck.dt *= static_cast<double>(k);
  deck.increments /= k;
}

// The nodal loads per DOF over the window: the scene's (constant, or each row's mean of the
// time function) and the interface load's rows; the loaded nodes go to `deck`.
NodalLoads nodal_loads(const DeckSetup& d, const FeModel& model,
                       const std::vector<SceneLoad>& loads, const LoadWindow& w,
                       CalculixDeck& deck) {
  NodalLoads n;
  n.constant.assign(static_cast<std::size_t>(model.n_dofs()), 0.0);
  const std::size_t n_rows = w.row_start.size();
  auto series = [&](int dof) -> std::vector<double>& {
    auto it = n.varying.find(dof);
    if (it == n.varying.end()) it = n.varying.emplace(dof, std::vector<double>(n_rows, 0.0)).first;
    return it->second;
  };
  for (const SceneLoad& s : loads) {
    if (s.as_gravity) continue;
    if (d.options.static_step || s.constant) {
      for (int k = 0; k < model.n_dofs(); ++k)
        n.constant[static_cast<std::size_t>(k)] += s.force(k);
      continue;
    }
    std::vector<double> factor(n_rows);
    for (std::size_t r = 0; r < n_rows; ++r)
      factor[r] = s.time.average(w.row_start[r], w.row_end[r]);
    for (int k = 0; k < model.n_dofs(); ++k)
      if (s.force(k) != 0.0) {
        std::vector<double>& v = series(k);
        for (std::size_t r = 0; r < n_rows; ++r) v[r] += factor[r] * s.force(k);
      }
  }
  const StoredInterfaceLoads* il = d.il;
  if (!d.options.static_step && il != nullptr) {
    for (std::size_t i = 0; i < il->nodes.size(); ++i)
      for (int c = 0; c < 2; ++c) {
        const Eigen::Index col = static_cast<Eigen::Index>(2 * i) + c;
        bool any = false;
        for (std::size_t r = 0; r < n_rows && !any; ++r)
          any = il->force(static_cast<Eigen::Index>(w.r0 + r), col) != 0.0;
        if (!any) continue;
        const int dof = 2 * il->nodes[i] + c;
        n.interface_dofs.insert(dof);
        std::vector<double>& v = series(dof);
        for (std::size_t r = 0; r < n_rows; ++r)
          v[r] += il->force(static_cast<Eigen::Index>(w.r0 + r), col);
      }
    std::set<int> loaded;
    for (int dof : n.interface_dofs) loaded.insert(dof / 2);
    deck.loaded_nodes = static_cast<int>(loaded.size());
  }
  for (auto& [dof, v] : n.varying)
    for (double& x : v) x += n.constant[static_cast<std::size_t>(dof)];
  return n;
}

// What is printed to the .dat: the options' elements and nodes (checked against the mesh), or
// by default every one for a static step, the scene's probes for a transient.
void choose_printed(const DeckSetup& d, const FeModel& model, CalculixDeck& deck) {
  const FeMesh& mesh = d.mesh;
  std::vector<int> print_elements = d.options.print_elements, print_nodes = d.options.print_nodes;
  for (int e : print_elements)
    if (e < 0 || e >= mesh.n_elements())
      throw InputError("export: --print-elements: element " + std::to_string(e) +
                       " is not in the mesh (0 to " + std::to_string(mesh.n_elements() - 1) + ")");
  for (int n : print_nodes)
    if (n < 0 || n >= mesh.n_nodes())
      throw InputError("export: --print-nodes: node " + std::to_string(n) +
                       " is not in the mesh (0 to " + std::to_string(mesh.n_nodes() - 1) + ")");
  if (d.options.static_step && print_elements.empty() && print_nodes.empty()) {
    for (int e = 0; e < mesh.n_elements(); ++e) print_elements.push_back(e);
    for (int n = 0; n < mesh.n_nodes(); ++n) print_nodes.push_back(n);
  } else if (print_elements.empty() && print_nodes.empty()) {
    // The scene's probes: the element at a point probe, every element at a node probe.
    for (const ProbeSpec& p : d.scene.output.probes) {
      if (p.at) {
        const int e = model.locate(*p.at);
        if (e >= 0) print_elements.push_back(e);
        continue;
      }
      const std::vector<int>& nodes = model.node_set(p.set);
      if (nodes.size() != 1) continue;
      print_nodes.push_back(nodes.front());
      const int node = nodes.front();
      const auto& start = model.node_element_start();
      const auto& slots = model.node_element_slots();
      for (int k = start[static_cast<std::size_t>(node)];
           k < start[static_cast<std::size_t>(node) + 1]; ++k)
        print_elements.push_back(slots[static_cast<std::size_t>(k)] / mesh.nodes_per_element());
    }
  }
  for (std::vector<int>* v : {&print_elements, &print_nodes}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  deck.printed_elements = print_elements;
  deck.printed_nodes = print_nodes;
}

// The notes on the element and the material: how CalculiX's elements differ from impactwall's.
void add_element_notes(const DeckSetup& d, CalculixDeck& deck) {
  std::vector<std::string>& notes = deck.notes;
  const BodySpec& body = d.body;
  notes.push_back("units SI (m, kg, s, N, Pa); CalculiX node and element numbers are "
                  "impactwall's (results.h5) plus 1");
  const std::string mass_word =
      body.mass == MassModel::lumped ? "lumped (HRZ)" : "consistent";
  if (d.tied)
    notes.push_back(deck.element_type + " (plane " + plane_word(body.plane) + ", T3 mesh, "
                    "--exact): each T3 as a six-node element whose mid-edge nodes (numbers " +
                    std::to_string(d.mesh.n_nodes() + 1) + " on) are tied to its corners by "
                    "*EQUATION: the T3's stiffness, and CalculiX's three in-plane mass points "
                    "integrate the T3's consistent mass exactly" +
                    (body.mass == MassModel::lumped ? "; the run used lumped mass, which "
                                                      "CalculiX has no equivalent of here"
                                                    : ""));
  else
    notes.push_back(
        deck.element_type + " (plane " + plane_word(body.plane) + ", " + (d.t6 ? "T6" : "T3") +
        "): CalculiX expands each into a layer of 3D elements (" + (d.t6 ? "C3D15" : "C3D6") +
        ") and integrates their mass at the stiffness points (" + (d.t6 ? "three" : "one") +
        " in the plane), where impactwall's " + mass_word +
        " mass is exact: the high modes differ" +
        (d.t6 ? "" : " (--exact writes a deck with the T3's consistent mass)") +
        " (docs/calculix.md)");
  if (d.as_strain)
    notes.push_back("plane stress as plane strain (--exact): E* = E (1 + 2 nu) / (1 + nu)^2 = " +
                    short_num(d.deck_e) + " Pa, nu* = nu / (1 + nu) = " + short_num(d.deck_nu) +
                    ", the same in-plane stiffness and stresses; CalculiX's S33 is then not 0 "
                    "(ignore it), the section is the scene's");
  if (!d.plane_strain)
    notes.push_back("plane stress: section " + short_num(deck.thickness) +
                    " m instead of the scene's " + short_num(body.thickness) +
                    " m (a thick layer is not in plane stress); every force is scaled by " +
                    short_num(deck.force_scale) + ", stresses are unchanged");
}

// The notes on the transient step: its scheme and increment, its start, and its load.
void add_step_notes(const DeckSetup& d, CalculixDeck& deck) {
  if (d.options.static_step) return;
  std::vector<std::string>& notes = deck.notes;
  const Scene& scene = d.scene;
  notes.push_back("*DYNAMIC, DIRECT, ALPHA=0: Newmark's average acceleration (HHT with alpha = "
                  "0), the scheme of SS22 with theta1 = theta2 = 1/2, at " +
                  (d.options.increment_steps > 1
                       ? std::to_string(d.options.increment_steps) + " of the run's steps DT, "
                       : std::string("the run's step DT = ")) +
                  short_num(deck.dt) + " s, " + std::to_string(deck.increments) + " increments");
  if (scene.transient.theta1 != 0.5 || scene.transient.theta2 != 0.5)
    notes.push_back("the run used SS22 theta1 = " + short_num(scene.transient.theta1) +
                    ", theta2 = " + short_num(scene.transient.theta2) + ", which damps the modes "
                    "DT does not resolve; ALPHA=0 does not: expect the high modes to differ");
  if (deck.origin > 0.0)
    notes.push_back("the step starts at run time " + short_num(deck.origin) + " s, the first "
                    "interface load: until then the wall rests (" +
                    (scene.loads.empty() ? std::string("it has no loads of its own")
                                         : std::string("in equilibrium under constant loads")) +
                    "); CalculiX's step time is the run time minus " + short_num(deck.origin) +
                    " s");
  if (d.il != nullptr)
    notes.push_back("interface load (output.interface_loads): the mean of each recorded "
                    "interval of " + std::to_string(d.il->every) + " FE step(s) as a table "
                    "through the interval midpoints, one *AMPLITUDE per loaded node and "
                    "direction, on " + std::to_string(deck.loaded_nodes) + " nodes");
  else
    notes.push_back("an FE-only run: the scene's loads only");
}

// The notes on the scene's own loads, the damping and a static start.
void add_load_notes(const DeckSetup& d, const std::vector<SceneLoad>& loads, CalculixDeck& deck) {
  std::vector<std::string>& notes = deck.notes;
  const CalculixOptions& options = d.options;
  int gravity_cards = 0, nodal_loads = 0;
  for (const SceneLoad& s : loads) (s.as_gravity ? gravity_cards : nodal_loads) += 1;
  if (!loads.empty()) {
    std::string what = std::to_string(loads.size()) + " load(s) of the scene:";
    if (gravity_cards > 0) what += " gravity as *DLOAD GRAV";
    if (gravity_cards > 0 && nodal_loads > 0) what += ",";
    if (nodal_loads > 0)
      what += " " + std::to_string(nodal_loads) + " as impactwall's nodal forces (*CLOAD)";
    what += options.static_step ? ", at full magnitude (time functions not applied, as "
                                  "impactwall's static analysis)"
                                : ", a time function as each interval's mean";
    notes.push_back(what);
  } else {
    notes.push_back("the scene has no loads on the wall (no gravity on it): only the interface "
                    "load is exported");
  }
  if (d.damped && !options.static_step)
    notes.push_back("Rayleigh damping C = " + short_num(d.damping_a0) + " M + " +
                    short_num(d.damping_a1) + " K (*DAMPING)");
  if (!options.static_step && d.scene.transient.static_start)
    notes.push_back("analysis.transient.initial = \"static\": a *STATIC step under the loads at "
                    "t = 0 comes first (its period is 1: the .dat gives the transient's times "
                    "as 1 + the step time)");
}

// The deck's head: the notes as comments and the *HEADING.
void write_heading(std::ostringstream& out, const Scene& scene, const StoredResults& results,
                   const std::vector<std::string>& notes) {
  out << "** impactwall export --format calculix: " << scene.title << "\n"
      << "** run: " << results.path << " (" << results.meta.program_version
      << ", scene sha256 " << results.meta.scene_sha256 << ")\n";
  for (const std::string& n : notes) out << "** - " << n << "\n";
  out << "** Run: ccx -i wall   (results in wall.dat and wall.frd; docs/calculix.md)\n"
      << "*HEADING\n"
      << (scene.title.empty() ? std::string("impactwall wall") : scene.title) << "\n";
}

// --exact: a mid node per mesh edge (0-based ids from n on), in element order.
MidNodes mid_nodes(const FeMesh& mesh) {
  MidNodes mids;
  for (int e = 0; e < mesh.n_elements(); ++e) {
    std::array<int, 3> m{};
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.elements(e, k), b = mesh.elements(e, (k + 1) % 3);
      const auto key = std::minmax(a, b);
      const int next = mesh.n_nodes() + static_cast<int>(mids.of_edge.size());
      const auto it = mids.of_edge.emplace(key, next);
      m[static_cast<std::size_t>(k)] = it.first->second;
    }
    mids.of_element.push_back(m);
  }
  return mids;
}

// *NODE and *ELEMENT (with --exact, the mid nodes and their *EQUATION ties).
void write_mesh(std::ostringstream& out, const FeMesh& mesh, const std::string& element_type,
                bool tied, const MidNodes& mids) {
  out << "*NODE, NSET=NALL\n";
  for (int i = 0; i < mesh.n_nodes(); ++i)
    out << i + 1 << ", " << num(mesh.nodes(i, 0)) << ", " << num(mesh.nodes(i, 1)) << "\n";
  const auto by_id = mids.by_id();
  for (const auto& [id, edge] : by_id)
    out << id + 1 << ", " << num(0.5 * (mesh.nodes(edge.first, 0) + mesh.nodes(edge.second, 0)))
        << ", " << num(0.5 * (mesh.nodes(edge.first, 1) + mesh.nodes(edge.second, 1))) << "\n";
  out << "*ELEMENT, TYPE=" << element_type << ", ELSET=EALL\n";
  // impactwall's node order (corners counter-clockwise, then the mid-edge nodes of edges
  // 0-1, 1-2, 2-0: docs/design.md, FEM) is CalculiX's.
  for (int e = 0; e < mesh.n_elements(); ++e) {
    out << e + 1;
    for (int k = 0; k < mesh.nodes_per_element(); ++k) out << ", " << mesh.elements(e, k) + 1;
    if (tied)
      for (int m : mids.of_element[static_cast<std::size_t>(e)]) out << ", " << m + 1;
    out << "\n";
  }
  if (tied) {
    // Each mid node moves as the mean of its edge's ends (x and y), so the element is the T3.
    out << "*EQUATION\n";
    for (const auto& [id, edge] : by_id)
      for (int d = 1; d <= 2; ++d)
        out << "3\n"
            << id + 1 << ", " << d << ", 1., " << edge.first + 1 << ", " << d << ", -0.5, "
            << edge.second + 1 << ", " << d << ", -0.5\n";
  }
}

// A set name not yet in `used` (CalculiX ignores case): the cleaned name, or with a number.
std::string unique_name(std::set<std::string>& used, const std::string& prefix,
                        const std::string& name) {
  std::string base = ccx_name(prefix, name), n = base;
  const auto upper = [](std::string t) {
    for (char& c : t) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return t;
  };
  for (int k = 2; used.count(upper(n)) != 0; ++k) n = base.substr(0, 70) + "_" + std::to_string(k);
  used.insert(upper(n));
  return n;
}

// The sets: the mesh's for the user (NS_name: a node set, ES_name: the nodes of an edge set),
// the supports' and the printed nodes and elements.
void write_sets(std::ostringstream& out, const DeckSetup& d, const FeModel& model,
                const CalculixDeck& deck) {
  std::set<std::string> used;
  for (const auto& [name, nodes] : d.mesh.node_sets) {
    if (nodes.empty()) continue;
    out << "*NSET, NSET=" << unique_name(used, "NS_", name) << "\n";
    write_ids(out, nodes);
  }
  for (const auto& [name, edges] : d.mesh.edge_sets) {
    std::set<int> nodes;
    for (Eigen::Index r = 0; r < edges.rows(); ++r)
      for (Eigen::Index c = 0; c < edges.cols(); ++c) nodes.insert(edges(r, c));
    if (nodes.empty()) continue;
    out << "*NSET, NSET=" << unique_name(used, "ES_", name) << "\n";
    write_ids(out, std::vector<int>(nodes.begin(), nodes.end()));
  }
  for (std::size_t i = 0; i < d.scene.supports.size(); ++i) {
    out << "*NSET, NSET=SUPPORT_" << i + 1 << "\n";
    write_ids(out, model.node_set(d.scene.supports[i].set));
  }
  if (!deck.printed_nodes.empty()) {
    out << "*NSET, NSET=PRINT_NODES\n";
    write_ids(out, deck.printed_nodes);
  }
  if (!deck.printed_elements.empty()) {
    out << "*ELSET, ELSET=PRINT_ELEMENTS\n";
    write_ids(out, deck.printed_elements);
  }
}

// The material (with its damping), the section and the supports' *BOUNDARY.
void write_material(std::ostringstream& out, const DeckSetup& d, const CalculixDeck& deck) {
  const std::string mat_name =
      ccx_name("", d.material.name.empty() ? "MATERIAL" : d.material.name);
  out << "*MATERIAL, NAME=" << mat_name << "\n"
      << "*ELASTIC\n"
      << num(d.deck_e) << ", " << num(d.deck_nu) << "\n"
      << "*DENSITY\n"
      << num(d.material.density) << "\n";
  if (!d.options.static_step && d.damped)
    out << "*DAMPING, ALPHA=" << num(d.damping_a0) << ", BETA=" << num(d.damping_a1) << "\n";
  out << "*SOLID SECTION, ELSET=EALL, MATERIAL=" << mat_name << "\n" << num(deck.thickness) << "\n";
  if (!d.scene.supports.empty()) {
    out << "*BOUNDARY\n";
    for (std::size_t i = 0; i < d.scene.supports.size(); ++i) {
      if (d.scene.supports[i].fix_x) out << "SUPPORT_" << i + 1 << ", 1, 1\n";
      if (d.scene.supports[i].fix_y) out << "SUPPORT_" << i + 1 << ", 2, 2\n";
    }
  }
}

// The *AMPLITUDE tables written: the name of each varying DOF's, and the gravity load's.
struct LoadTables {
  std::map<int, std::string> of_dof;
  std::string gravity;   // empty: gravity (if any) is constant
};

// The name of a DOF's table: LOAD_N<node>_X or _Y (CalculiX numbers).
std::string dof_table_name(int dof) {
  std::string name = "LOAD_N";
  name += std::to_string(dof / 2 + 1);
  name += dof % 2 == 0 ? "_X" : "_Y";
  return name;
}

// The tables: one per varying DOF (with the interface load's impulse), one per time-varying
// gravity load.
LoadTables write_tables(std::ostringstream& out, const CalculixOptions& options,
                        const std::vector<SceneLoad>& loads, const NodalLoads& nodal,
                        const LoadWindow& w, CalculixDeck& deck) {
  LoadTables tables;
  for (const auto& [dof, v] : nodal.varying) {
    std::vector<double> scaled(v.size());
    for (std::size_t r = 0; r < v.size(); ++r) scaled[r] = deck.force_scale * v[r];
    const std::vector<AmplitudePoint> table =
        interval_mean_table(w.row_start, w.row_end, scaled, deck.origin);
    const std::string name = dof_table_name(dof);
    write_table(out, name, table);
    tables.of_dof[dof] = name;
    ++deck.amplitudes;
    deck.amplitude_points += static_cast<long>(table.size());
    if (nodal.interface_dofs.count(dof) != 0) {
      const double impulse = table_integral(table, 0.0, deck.duration);
      (dof % 2 == 0 ? deck.impulse_x : deck.impulse_y) += impulse;
    }
  }
  const std::size_t n_rows = w.row_start.size();
  for (const SceneLoad& s : loads)
    if (s.as_gravity && !s.constant && !options.static_step) {
      std::vector<double> factor(n_rows);
      for (std::size_t r = 0; r < n_rows; ++r)
        factor[r] = s.time.average(w.row_start[r], w.row_end[r]);
      const std::vector<AmplitudePoint> table =
          interval_mean_table(w.row_start, w.row_end, factor, deck.origin);
      tables.gravity = "GRAVITY";
      write_table(out, tables.gravity, table);
      ++deck.amplitudes;
      deck.amplitude_points += static_cast<long>(table.size());
    }
  return tables;
}

// The loads at one time (the static steps): gravity and the nodal totals, at full magnitude
// or at their time functions' values at t.
void write_loads_at(std::ostringstream& out, const std::vector<SceneLoad>& loads,
                    const FeModel& model, double scale, double t, bool full) {
  for (const SceneLoad& s : loads) {
    if (!s.as_gravity) continue;
    const double f = full ? 1.0 : s.time.value(t);
    const double g = s.acceleration.norm();
    if (g == 0.0 || f == 0.0) continue;
    out << "*DLOAD\nEALL, GRAV, " << num(f * g) << ", " << num(s.acceleration.x() / g) << ", "
        << num(s.acceleration.y() / g) << ", 0.\n";
  }
  std::vector<double> total(static_cast<std::size_t>(model.n_dofs()), 0.0);
  for (const SceneLoad& s : loads) {
    if (s.as_gravity) continue;
    const double f = full ? 1.0 : s.time.value(t);
    for (int d = 0; d < model.n_dofs(); ++d) total[static_cast<std::size_t>(d)] += f * s.force(d);
  }
  bool header = false;
  for (int d = 0; d < model.n_dofs(); ++d) {
    if (total[static_cast<std::size_t>(d)] == 0.0) continue;
    if (!header) out << "*CLOAD\n";
    header = true;
    out << d / 2 + 1 << ", " << d % 2 + 1 << ", " << num(scale * total[static_cast<std::size_t>(d)])
        << "\n";
  }
}

// The output requests. CalculiX has one output frequency for every output request (the last
// one given applies).
void write_outputs(std::ostringstream& out, const CalculixDeck& deck, int every, bool frd) {
  const std::string freq = every > 0 ? ", FREQUENCY=" + std::to_string(every) : "";
  if (!deck.printed_nodes.empty()) out << "*NODE PRINT, NSET=PRINT_NODES" << freq << "\nU\n";
  if (!deck.printed_elements.empty())
    out << "*EL PRINT, ELSET=PRINT_ELEMENTS" << freq << "\nS\n";
  if (frd)
    out << "*NODE FILE" << freq << "\nU\n"
        << "*EL FILE" << freq << "\nS\n";
}

// The transient: a static step first for a static start, then the *DYNAMIC step with its
// gravity, its constant nodal loads and a *CLOAD per table.
void write_transient_steps(std::ostringstream& out, const DeckSetup& d, const FeModel& model,
                           const std::vector<SceneLoad>& loads, const NodalLoads& nodal,
                           const LoadTables& tables, const CalculixDeck& deck) {
  if (d.scene.transient.static_start) {
    // CalculiX wants an energy output in the first step of a run with a *DYNAMIC step; its
    // .dat then gives the dynamic step's times as 1 (this step's period) + the step time.
    out << "** Equilibrium under the loads at t = 0 (analysis.transient.initial = static).\n"
        << "*STEP\n*STATIC\n";
    write_loads_at(out, loads, model, deck.force_scale, 0.0, false);
    out << "*EL PRINT, ELSET=EALL, TOTALS=ONLY\nELSE\n*END STEP\n";
  }
  out << "** The transient at the run's step.\n"
      << "*STEP, INC=" << deck.increments + 100 << "\n"
      << "*DYNAMIC, DIRECT, ALPHA=0\n"
      << tnum(deck.dt) << ", " << tnum(deck.duration) << "\n";
  for (const SceneLoad& s : loads) {
    if (!s.as_gravity) continue;
    const double g = s.acceleration.norm();
    if (g == 0.0) continue;
    out << "*DLOAD" << (tables.gravity.empty() ? "" : ", AMPLITUDE=" + tables.gravity) << "\n"
        << "EALL, GRAV, " << num(g) << ", " << num(s.acceleration.x() / g) << ", "
        << num(s.acceleration.y() / g) << ", 0.\n";
  }
  bool header = false;
  for (int k = 0; k < model.n_dofs(); ++k) {
    const double c = nodal.constant[static_cast<std::size_t>(k)];
    if (c == 0.0 || tables.of_dof.count(k) != 0) continue;
    if (!header) out << "*CLOAD\n";
    header = true;
    out << k / 2 + 1 << ", " << k % 2 + 1 << ", " << num(deck.force_scale * c) << "\n";
  }
  for (const auto& [dof, name] : tables.of_dof)
    out << "*CLOAD, AMPLITUDE=" << name << "\n" << dof / 2 + 1 << ", " << dof % 2 + 1 << ", 1.\n";
  write_outputs(out, deck, std::max(1, d.options.every), d.options.frd);
  out << "*END STEP\n";
}

}  // namespace

CalculixDeck calculix_deck(const Scene& scene, const StoredResults& results,
                           const CalculixOptions& options) {
  check_exportable(scene, results, options);
  const FeMesh& mesh = results.mesh;
  const BodySpec& body = scene.bodies.front();
  DeckSetup d{.scene = scene, .results = results, .options = options, .mesh = mesh, .body = body,
              .material = scene.material(body.material)};
  d.il = results.interface_loads ? &*results.interface_loads : nullptr;
  d.t6 = mesh.order == 2;
  // --exact: each T3 as a six-node element with its mid-edge nodes tied to the corners, and
  // plane stress as plane strain with the material of the same in-plane stiffness.
  d.tied = options.exact;
  d.as_strain = options.exact && body.plane == PlaneModel::stress;
  d.plane_strain = body.plane == PlaneModel::strain || d.as_strain;
  const double nu = d.material.poisson_ratio;
  d.deck_e = d.as_strain ? d.material.youngs_modulus * (1 + 2 * nu) / ((1 + nu) * (1 + nu))
                         : d.material.youngs_modulus;
  d.deck_nu = d.as_strain ? nu / (1 + nu) : nu;

  Elastic2D mat;
  mat.youngs_modulus = d.material.youngs_modulus;
  mat.poisson_ratio = d.material.poisson_ratio;
  mat.density = d.material.density;
  mat.thickness = body.thickness;
  mat.plane = body.plane;
  const FeModel model(mesh, mat, body.mass);
  set_damping(mat, d);

  CalculixDeck deck;
  deck.nodes = mesh.n_nodes();
  deck.elements = mesh.n_elements();
  deck.element_type = std::string(d.plane_strain ? "CPE" : "CPS") + (d.t6 || d.tied ? "6" : "3");
  deck.thickness = d.plane_strain ? body.thickness : options.plane_stress_thickness;
  deck.force_scale = deck.thickness / body.thickness;

  const std::vector<SceneLoad> loads = scene_loads(scene, model);
  const LoadWindow window = load_window(d, loads, deck);
  apply_increment_steps(options, deck);
  const NodalLoads nodal = nodal_loads(d, model, loads, window, deck);
  choose_printed(d, model, deck);
  add_element_notes(d, deck);
  add_step_notes(d, deck);
  add_load_notes(d, loads, deck);

  std::ostringstream out;
  write_heading(out, scene, results, deck.notes);
  const MidNodes mids = d.tied ? mid_nodes(mesh) : MidNodes{};
  write_mesh(out, mesh, deck.element_type, d.tied, mids);
  write_sets(out, d, model, deck);
  write_material(out, d, deck);
  const LoadTables tables = write_tables(out, options, loads, nodal, window, deck);
  if (options.static_step) {
    out << "** The scene's loads at full magnitude (impactwall's static analysis).\n"
        << "*STEP\n*STATIC\n";
    write_loads_at(out, loads, model, deck.force_scale, 0.0, true);
    write_outputs(out, deck, 0, true);
    out << "*END STEP\n";
  } else {
    write_transient_steps(out, d, model, loads, nodal, tables, deck);
  }
  deck.text = out.str();
  return deck;
}

CalculixDeck export_run(const std::string& run_dir, const std::string& format,
                        const std::string& out_dir, const CalculixOptions& options) {
  namespace fs = std::filesystem;
  std::string allowed;
  bool known = false;
  for (const char* f : kExportFormats) {
    allowed += (allowed.empty() ? "" : ", ") + std::string(f);
    known = known || format == f;
  }
  if (!known)
    throw InputError("export: unknown format '" + format + "' (allowed: " + allowed + ")");
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec))
    throw InputError(run_dir + ": no such folder (give the output folder of `impactwall run`)");
  const std::string h5 = (fs::path(run_dir) / "results.h5").string();
  if (!fs::is_regular_file(h5, ec))
    throw InputError(h5 + ": not found (give the output folder of `impactwall run`)");
  const StoredResults results = read_results(h5);
  const Scene scene = stored_scene(results, (fs::path(run_dir) / "summary.json").string());
  CalculixDeck deck = calculix_deck(scene, results, options);
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(out_dir + ": cannot create the folder: " + ec.message());
  const std::string path = (fs::path(out_dir) / "wall.inp").string();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << deck.text;
    out.close();
    if (!out) throw InputError(tmp + ": cannot write the deck");
  }
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot write the deck: " + ec.message());
  return deck;
}

}  // namespace iw

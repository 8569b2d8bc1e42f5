// ResultsReader (see results_reader.h), through the checked reads of core/io/hdf5.h: a file
// cut short or from another program gives a message naming the dataset.
#include "core/results/results_reader.h"

#include "core/error.h"
#include "core/io/hdf5.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>

namespace iw {
namespace {

using File = h5::ReadFile;

/// Each column of a series must have the length of the first.
void same_length(const File& f, const std::string& group, std::size_t rows,
                 std::initializer_list<const std::vector<double>*> columns) {
  for (const auto* c : columns)
    if (c->size() != rows)
      f.fail(group, "its datasets differ in length (" + std::to_string(c->size()) + " against " +
                        std::to_string(rows) + ")");
}

}  // namespace

const ProbeHistory* StoredResults::probe(const std::string& name) const {
  for (const auto& p : probes)
    if (p.name == name) return &p;
  return nullptr;
}

const SectionHistory* StoredResults::section(const std::string& name) const {
  for (const auto& s : sections)
    if (s.name == name) return &s;
  return nullptr;
}

namespace {

/// /meta and /mesh.
void read_meta_and_mesh(const File& f, StoredResults& r) {
  r.meta.program_version = f.attr_string("/meta", "program_version");
  r.meta.scene_sha256 = f.attr_string("/meta", "scene_sha256");
  r.meta.scene_path = f.attr_string("/meta", "scene_path");
  if (f.has_attr("/meta", "scene_dir")) r.meta.scene_dir = f.attr_string("/meta", "scene_dir");
  r.meta.plane = f.attr_string("/meta", "plane");
  r.meta.thickness = f.attr_double("/meta", "thickness");
  r.created = f.attr_string("/meta", "created");
  r.meta.scene_text = f.strings("/meta/scene_text", true).front();

  r.mesh.nodes = f.matrix("/mesh/nodes", -1, 2);
  r.mesh.order = f.attr_int("/mesh/elements", "order");
  if (r.mesh.order != 1 && r.mesh.order != 2) f.fail("/mesh/elements@order", "must be 1 or 2");
  r.mesh.elements = f.int_matrix("/mesh/elements", r.mesh.nodes_per_element());
  if (r.mesh.elements.size() > 0 &&
      (r.mesh.elements.minCoeff() < 0 || r.mesh.elements.maxCoeff() >= r.mesh.n_nodes()))
    f.fail("/mesh/elements", "node index out of range");
  for (const std::string& name : f.children("/mesh/node_sets"))
    r.mesh.node_sets[name] = f.ints("/mesh/node_sets/" + name);
  for (const std::string& name : f.children("/mesh/edge_sets"))
    r.mesh.edge_sets[name] = f.int_matrix("/mesh/edge_sets/" + name, r.mesh.order + 1);

}

/// The FE snapshots (/time, /snapshots).
void read_snapshots(const File& f, StoredResults& r) {
  const std::vector<double> times = f.doubles("/time");
  const Eigen::Index n = r.mesh.n_nodes(), e = r.mesh.n_elements();
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::string g = "/snapshots/" + std::to_string(k);
    StoredSnapshot s;
    s.time = f.attr_double(g, "time");
    s.displacement = f.matrix(g + "/displacement", n, 2);
    s.velocity = f.matrix(g + "/velocity", n, 2);
    s.stress = f.matrix(g + "/stress", e, 3);
    s.stress_nodal = f.matrix(g + "/stress_nodal", n, 3);
    const std::vector<double> vm = f.doubles(g + "/von_mises_nodal");
    if (static_cast<Eigen::Index>(vm.size()) != n)
      f.fail(g + "/von_mises_nodal", "one value per node expected");
    s.von_mises_nodal = Eigen::Map<const Eigen::VectorXd>(vm.data(), n);
    r.snapshots.push_back(std::move(s));
  }

}

/// The probe and section histories.
void read_probes_and_sections(const File& f, StoredResults& r) {
  for (const std::string& name : f.children("/probes")) {
    const std::string g = "/probes/" + name;
    ProbeHistory p;
    p.name = name;
    p.position = {f.attr_double(g, "x"), f.attr_double(g, "y")};
    p.node = f.attr_int(g, "node");
    p.t = f.doubles(g + "/t");
    p.sigma_xx = f.doubles(g + "/sigma_xx");
    p.sigma_yy = f.doubles(g + "/sigma_yy");
    p.sigma_xy = f.doubles(g + "/sigma_xy");
    p.von_mises = f.doubles(g + "/von_mises");
    same_length(f, g, p.t.size(), {&p.sigma_xx, &p.sigma_yy, &p.sigma_xy, &p.von_mises});
    for (std::size_t k = 0; k < p.t.size(); ++k)
      if (k == 0 || p.von_mises[k] > p.max_von_mises) {
        p.max_von_mises = p.von_mises[k];
        p.time_of_max = p.t[k];
      }
    r.probes.push_back(std::move(p));
  }
  for (const std::string& name : f.children("/sections")) {
    const std::string g = "/sections/" + name;
    SectionHistory s;
    s.name = name;
    s.t = f.doubles(g + "/t");
    s.normal = f.doubles(g + "/N");
    s.shear = f.doubles(g + "/V");
    s.moment = f.doubles(g + "/M");
    same_length(f, g, s.t.size(), {&s.normal, &s.shear, &s.moment});
    r.sections.push_back(std::move(s));
  }
  StoredEnergy& en = r.energy;
  en.t = f.doubles("/energy/t");
  en.kinetic = f.doubles("/energy/kinetic");
  en.strain = f.doubles("/energy/strain");
  en.external_work = f.doubles("/energy/external_work");
  en.damping_dissipated = f.doubles("/energy/damping_dissipated");
  same_length(f, "/energy", en.t.size(),
              {&en.kinetic, &en.strain, &en.external_work, &en.damping_dissipated});

}

/// The discs: their initial state and snapshots.
void read_discs(const File& f, StoredResults& r) {
  r.has_discs = f.exists("/discs");
  if (r.has_discs) {
    r.disc_ids = f.ints("/discs/initial/id");
    r.disc_radius = f.doubles("/discs/initial/radius");
    r.disc_material = f.ints("/discs/initial/material");
    r.disc_materials = f.strings("/discs/materials", false);
    r.disc_thickness = f.attr_double("/discs/initial", "thickness");
    if (r.disc_radius.size() != r.disc_ids.size() || r.disc_material.size() != r.disc_ids.size())
      f.fail("/discs/initial", "id, radius and material differ in length");
    const std::vector<double> disc_times = f.doubles("/disc_time");
    for (std::size_t k = 0; k < disc_times.size(); ++k) {
      const std::string g = "/disc_snapshots/" + std::to_string(k);
      StoredDiscSnapshot s;
      s.time = f.attr_double(g, "time");
      s.id = f.ints(g + "/id");
      const auto m = static_cast<Eigen::Index>(s.id.size());
      const Eigen::MatrixXd pos = f.matrix(g + "/position", m, 2);
      const Eigen::MatrixXd vel = f.matrix(g + "/velocity", m, 2);
      for (Eigen::Index i = 0; i < m; ++i) {
        s.x.push_back(pos(i, 0));
        s.y.push_back(pos(i, 1));
        s.vx.push_back(vel(i, 0));
        s.vy.push_back(vel(i, 1));
      }
      s.theta = f.doubles(g + "/theta");
      s.omega = f.doubles(g + "/omega");
      s.radius = f.doubles(g + "/radius");
      same_length(f, g, s.id.size(), {&s.theta, &s.omega, &s.radius});
      r.disc_snapshots.push_back(std::move(s));
    }
  }
}

/// The series beside them: the DEM ledger, the interface load, the wall load and the base motion.
void read_records(const File& f, StoredResults& r) {
  if (f.exists("/dem_energy")) {
    r.dem_energy.emplace_back("t", f.doubles("/dem_energy/t"));
    for (const std::string& name : f.children("/dem_energy")) {
      if (name == "t") continue;
      r.dem_energy.emplace_back(name, f.doubles("/dem_energy/" + name));
      same_length(f, "/dem_energy", r.dem_energy.front().second.size(),
                  {&r.dem_energy.back().second});
    }
  }
  if (f.exists("/interface_loads")) {
    const std::string g = "/interface_loads";
    StoredInterfaceLoads il;
    il.every = f.attr_int(g, "every");
    il.dt = f.attr_double(g, "dt");
    if (il.every < 1 || !(il.dt > 0.0)) f.fail(g, "every must be >= 1 and dt > 0");
    il.nodes = f.ints(g + "/nodes");
    for (std::size_t i = 0; i < il.nodes.size(); ++i)
      if (il.nodes[i] < 0 || il.nodes[i] >= r.mesh.n_nodes() ||
          (i > 0 && il.nodes[i] <= il.nodes[i - 1]))
        f.fail(g + "/nodes", "not ascending node indices of the mesh");
    il.t_start = f.doubles(g + "/t_start");
    il.t_end = f.doubles(g + "/t_end");
    same_length(f, g, il.t_start.size(), {&il.t_end});
    std::vector<std::size_t> dims;
    const std::vector<double> v = f.array(g + "/force", 3, dims);
    if (dims[0] != il.t_start.size() || dims[1] != il.nodes.size() || dims[2] != 2)
      f.fail(g + "/force", "shape " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                               " x " + std::to_string(dims[2]) + ", expected " +
                               std::to_string(il.t_start.size()) + " x " +
                               std::to_string(il.nodes.size()) + " x 2");
    il.force = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                              Eigen::RowMajor>>(
        v.data(), static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(2 * dims[1]));
    r.interface_loads = std::move(il);
  }
  if (f.exists("/wall_load")) {
    const std::string g = "/wall_load";
    WallLoadHistory w;
    w.t_start = f.doubles(g + "/t_start");
    w.t_end = f.doubles(g + "/t_end");
    w.fx = f.doubles(g + "/fx");
    w.fy = f.doubles(g + "/fy");
    w.y_fx = f.doubles(g + "/y_fx");
    w.x_fy = f.doubles(g + "/x_fy");
    same_length(f, g, w.t_end.size(), {&w.t_start, &w.fx, &w.fy, &w.y_fx, &w.x_fy});
    for (std::size_t k = 0; k < w.size(); ++k)
      if (!(w.t_end[k] > w.t_start[k]) || (k > 0 && w.t_start[k] < w.t_end[k - 1] - 1e-12))
        f.fail(g + "/t_start", "row " + std::to_string(k) + " is not an interval after the last");
    r.wall_load = std::move(w);
  }
  if (f.exists("/base_motion")) {
    const std::string g = "/base_motion";
    BaseMotionHistory b;
    b.t = f.doubles(g + "/t");
    b.slide = f.doubles(g + "/slide");
    b.rotation = f.doubles(g + "/rotation");
    b.uplift = f.doubles(g + "/uplift");
    same_length(f, g, b.t.size(), {&b.slide, &b.rotation, &b.uplift});
    r.base_motion = std::move(b);
  }
}

}  // namespace

StoredResults read_results(const std::string& path) {
  const File f(path);
  StoredResults r;
  r.path = path;

  read_meta_and_mesh(f, r);
  read_snapshots(f, r);
  read_probes_and_sections(f, r);
  read_discs(f, r);
  read_records(f, r);
  return r;
}

std::vector<CoupledSnapshot> coupled_snapshots(const StoredResults& results) {
  if (!results.has_discs)
    throw InputError(results.path + ": /discs: no discs (not a coupled run)");
  // A coupled run whose [output] asked for no snapshot has neither kind.
  if (results.disc_snapshots.empty() && results.snapshots.empty()) return {};
  if (results.disc_snapshots.empty())
    throw InputError(results.path + ": /disc_snapshots: no disc snapshot (not a coupled run)");
  if (results.snapshots.empty())
    throw InputError(results.path + ": /snapshots: no FE snapshot (not a coupled run)");
  std::vector<CoupledSnapshot> out;
  for (const StoredDiscSnapshot& d : results.disc_snapshots) {
    const StoredSnapshot* fe = &results.snapshots.front();
    for (const StoredSnapshot& s : results.snapshots)
      if (std::abs(s.time - d.time) < std::abs(fe->time - d.time)) fe = &s;
    CoupledSnapshot c;
    c.t = fe->time;
    c.x = d.x;
    c.y = d.y;
    c.radius = d.radius;
    c.displacement.resize(2 * fe->displacement.rows());
    for (Eigen::Index i = 0; i < fe->displacement.rows(); ++i) {
      c.displacement(2 * i) = fe->displacement(i, 0);
      c.displacement(2 * i + 1) = fe->displacement(i, 1);
    }
    c.von_mises = fe->von_mises_nodal;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace iw

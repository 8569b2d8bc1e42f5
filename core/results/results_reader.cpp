// ResultsReader (see results_reader.h): the HDF5 C API, read-only. Each object is checked for
// existence, type and shape before it is read, so a file cut short or from another program
// gives a message naming the dataset rather than an HDF5 error stack.
#include "core/results/results_reader.h"

#include "core/error.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>

namespace iw {
namespace {

static_assert(sizeof(int) == 4, "results reader assumes a 32-bit int");

// Owns one HDF5 identifier; closing errors are ignored (read-only handles).
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }

 private:
  hid_t id_;
  Closer closer_;
};

herr_t innermost_error(unsigned n, const H5E_error2_t* err, void* client) {
  if (n == 0 && err->desc != nullptr) *static_cast<std::string*>(client) = err->desc;
  return 0;
}

std::string hdf5_error() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost_error, &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? std::string("HDF5 error") : text;
}

class File {
 public:
  explicit File(const std::string& path) : path_(path), file_(open(path), H5Fclose) {}

  [[noreturn]] void fail(const std::string& object, const std::string& problem) const {
    throw InputError(std::string(path_).append(": ").append(object).append(": ").append(problem));
  }

  /// Whether every component of `object` ("/a/b/c") exists.
  bool exists(const std::string& object) const {
    std::string prefix;
    std::size_t start = 1;
    while (start <= object.size()) {
      const std::size_t end = std::min(object.find('/', start), object.size());
      prefix.append("/").append(object, start, end - start);
      const htri_t there = H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT);
      if (there <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
      start = end + 1;
    }
    return true;
  }
  void require(const std::string& object, const char* what) const {
    if (!exists(object))
      fail(object, std::string(what).append(" is missing (not a complete impactwall results "
                                            "file, or written by an older version)"));
  }

  /// Names of the members of a group, in name order.
  std::vector<std::string> children(const std::string& group) const {
    require(group, "group");
    Handle g(H5Gopen2(file_.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
    if (g.get() < 0) fail(group, "cannot open the group: " + hdf5_error());
    H5G_info_t info;
    if (H5Gget_info(g.get(), &info) < 0) fail(group, "cannot list the group: " + hdf5_error());
    std::vector<std::string> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      const ssize_t size = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i,
                                              nullptr, 0, H5P_DEFAULT);
      if (size < 0) fail(group, "cannot list the group: " + hdf5_error());
      std::string name(static_cast<std::size_t>(size) + 1, '\0');
      H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(),
                         H5P_DEFAULT);
      name.resize(static_cast<std::size_t>(size));
      names.push_back(name);
    }
    return names;
  }

  /// A numeric dataset of `rank` dimensions (its shape in `dims`), read as `memory_type`.
  template <class T>
  std::vector<T> read(const std::string& path, int rank, std::vector<hsize_t>& dims,
                      H5T_class_t type_class, hid_t memory_type) const {
    require(path, "dataset");
    Handle set(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT), H5Dclose);
    if (set.get() < 0) fail(path, "cannot open the dataset: " + hdf5_error());
    Handle type(H5Dget_type(set.get()), H5Tclose);
    if (H5Tget_class(type.get()) != type_class)
      fail(path, type_class == H5T_FLOAT ? "expected floating-point values"
                                         : "expected integer values");
    Handle space(H5Dget_space(set.get()), H5Sclose);
    if (H5Sget_simple_extent_ndims(space.get()) != rank)
      fail(path, "expected " + std::to_string(rank) + " dimension(s), found " +
                     std::to_string(H5Sget_simple_extent_ndims(space.get())));
    dims.assign(static_cast<std::size_t>(rank), 0);
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    hsize_t count = 1;
    for (hsize_t d : dims) count *= d;
    std::vector<T> values(count);
    if (count > 0 &&
        H5Dread(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
      fail(path, "cannot read the dataset: " + hdf5_error());
    return values;
  }
  std::vector<double> doubles(const std::string& path) const {
    std::vector<hsize_t> dims;
    return read<double>(path, 1, dims, H5T_FLOAT, H5T_NATIVE_DOUBLE);
  }
  std::vector<int> ints(const std::string& path) const {
    std::vector<hsize_t> dims;
    return read<int>(path, 1, dims, H5T_INTEGER, H5T_NATIVE_INT);
  }
  /// A 2D double dataset of `cols` columns (rows checked against `rows` unless negative).
  Eigen::MatrixXd matrix(const std::string& path, Eigen::Index rows, Eigen::Index cols) const {
    std::vector<hsize_t> dims;
    const std::vector<double> v = read<double>(path, 2, dims, H5T_FLOAT, H5T_NATIVE_DOUBLE);
    check_shape(path, dims, rows, cols);
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        v.data(), static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  }
  Eigen::MatrixXi int_matrix(const std::string& path, Eigen::Index cols) const {
    std::vector<hsize_t> dims;
    const std::vector<int> v = read<int>(path, 2, dims, H5T_INTEGER, H5T_NATIVE_INT);
    check_shape(path, dims, -1, cols);
    return Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        v.data(), static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
  }
  void check_shape(const std::string& path, const std::vector<hsize_t>& dims, Eigen::Index rows,
                   Eigen::Index cols) const {
    if ((rows >= 0 && dims[0] != static_cast<hsize_t>(rows)) ||
        (cols >= 0 && dims[1] != static_cast<hsize_t>(cols)))
      fail(path, "shape " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
                     ", expected " + (rows >= 0 ? std::to_string(rows) : std::string("n")) +
                     " x " + std::to_string(cols));
  }

  /// Variable-length UTF-8 strings: a scalar dataset or a 1D one.
  std::vector<std::string> strings(const std::string& path, bool scalar) const {
    require(path, "dataset");
    Handle set(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT), H5Dclose);
    if (set.get() < 0) fail(path, "cannot open the dataset: " + hdf5_error());
    Handle type(H5Dget_type(set.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0)
      fail(path, "expected variable-length strings");
    Handle space(H5Dget_space(set.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank != (scalar ? 0 : 1))
      fail(path, scalar ? "expected a single string" : "expected a list of strings");
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    std::vector<char*> texts(static_cast<std::size_t>(std::max<hssize_t>(count, 0)), nullptr);
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5T_CSET_UTF8);
    if (!texts.empty() &&
        H5Dread(set.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, texts.data()) < 0)
      fail(path, "cannot read the dataset: " + hdf5_error());
    std::vector<std::string> out;
    for (char* t : texts) {
      out.emplace_back(t != nullptr ? t : "");
      H5free_memory(t);
    }
    return out;
  }

  /// A scalar attribute of `object`.
  Handle attribute(const std::string& object, const char* name, H5T_class_t type_class) const {
    require(object, "object");
    const std::string where = std::string(object).append("@").append(name);
    if (H5Aexists_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT) <= 0)
      fail(where, "attribute is missing");
    Handle a(H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT),
             H5Aclose);
    if (a.get() < 0) fail(where, "cannot open the attribute: " + hdf5_error());
    Handle type(H5Aget_type(a.get()), H5Tclose);
    if (H5Tget_class(type.get()) != type_class) fail(where, "unexpected type");
    return a;
  }
  double attr_double(const std::string& object, const char* name) const {
    const Handle a = attribute(object, name, H5T_FLOAT);
    double v = 0.0;
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0)
      fail(object, "cannot read " + std::string(name));
    return v;
  }
  int attr_int(const std::string& object, const char* name) const {
    const Handle a = attribute(object, name, H5T_INTEGER);
    int v = 0;
    if (H5Aread(a.get(), H5T_NATIVE_INT, &v) < 0) fail(object, "cannot read " + std::string(name));
    return v;
  }
  bool has_attr(const std::string& object, const char* name) const {
    return H5Aexists_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT) > 0;
  }
  std::string attr_string(const std::string& object, const char* name) const {
    const Handle a = attribute(object, name, H5T_STRING);
    Handle type(H5Aget_type(a.get()), H5Tclose);
    if (H5Tis_variable_str(type.get()) <= 0) fail(object, std::string(name) + " is not a string");
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5T_CSET_UTF8);
    char* text = nullptr;
    if (H5Aread(a.get(), memory.get(), &text) < 0) fail(object, "cannot read " + std::string(name));
    std::string out = text != nullptr ? text : "";
    H5free_memory(text);
    return out;
  }

 private:
  static hid_t open(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      throw InputError(path + ": results file not found");
    if (H5Fis_hdf5(path.c_str()) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw InputError(path + ": not an HDF5 file (damaged, or not a results file)");
    }
    const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0)
      throw InputError(path +
                       ": cannot open the HDF5 file (damaged or cut short?): " + hdf5_error());
    return id;
  }

  std::string path_;
  Handle file_;
};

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

StoredResults read_results(const std::string& path) {
  const File f(path);
  StoredResults r;
  r.path = path;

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
    std::vector<hsize_t> dims;
    const std::vector<double> v =
        f.read<double>(g + "/force", 3, dims, H5T_FLOAT, H5T_NATIVE_DOUBLE);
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

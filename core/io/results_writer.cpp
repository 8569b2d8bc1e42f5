// ResultsWriter: the HDF5 results file (layout in docs/results-format.md) and the XDMF 3 file
// beside it. This is the only part of core that includes hdf5.h, so that HDF5 stays a private
// dependency of iw_core.
//
// Design notes:
// - Time series (probes, sections, energy, /time) are 1D extendible chunked datasets. Appends
//   go to in-memory buffers and reach HDF5 in blocks (at a snapshot, at flush()/close(), or when
//   one series holds kFlushRows rows), so a million probe samples cost a few hundred HDF5 writes.
// - write_snapshot ends with H5Fflush and then rewrites the XDMF (temp file + rename), so the
//   XDMF never names a snapshot that is not on disk and an interrupted run keeps every completed
//   snapshot.
// - Every HDF5 return code is checked; HDF5's own stderr printing is switched off and the error
//   stack is folded into the exception message instead.
#include "core/io/results_writer.h"

#include "core/error.h"

#include "core/io/hdf5_handle.h"

#include <hdf5.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <type_traits>
#include <utility>

namespace iw {
namespace {

using h5::Hid;

// Rows per chunk of the extendible datasets: 32 KiB of float64, large enough for deflate to
// work well and small enough that the last, partly filled chunk is cheap to rewrite.
constexpr hsize_t kChunkRows = 4096;
// A series is written to the file once it has buffered this many rows.
constexpr std::size_t kFlushRows = 4096;
constexpr unsigned kDeflateLevel = 4;

// /mesh/elements and the node/edge sets are written from int as int32.
static_assert(sizeof(int) == 4, "results writer assumes a 32-bit int");

using RowMajorXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMajorXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// HDF5 object names must not contain '/' (it would silently become a path) and "." names the
// parent itself; set, probe and section names come from user input, hence InputError.
void check_object_name(const std::string& name, const std::string& what) {
  if (name.empty() || name == "." || name.find('/') != std::string::npos) {
    throw InputError("results: " + what + " name '" + name +
                     "' cannot be an HDF5 object name (it must be non-empty, not '.', and "
                     "contain no '/')");
  }
}

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

// Shortest text that reads back as the same double, so XDMF times match /time exactly.
std::string format_double(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// One buffered, extendible group of 1D float64 datasets sharing a row count.
struct Series {
  std::vector<std::string> paths;           // full dataset paths, for messages
  std::vector<Hid> datasets;                 // open for the life of the file
  std::vector<std::vector<double>> columns;  // rows not yet written, one vector per dataset
  hsize_t rows_written = 0;

  std::size_t rows_buffered() const { return columns.empty() ? 0 : columns.front().size(); }
};

}  // namespace

const std::vector<std::string> kEnergyColumns{"t", "kinetic", "strain", "external_work",
                                              "damping_dissipated"};
const std::vector<std::string> kProbeColumns{"t", "sigma_xx", "sigma_yy", "sigma_xy", "von_mises"};
const std::vector<std::string> kSectionColumns{"t", "N", "V", "M"};
const std::vector<std::string> kInterfaceColumns{"t_start", "t_end"};
const std::vector<std::string> kWallLoadColumns{"t_start", "t_end", "fx", "fy", "y_fx", "x_fy"};
const std::vector<std::string> kBaseMotionColumns{"t", "slide", "rotation", "uplift"};

struct ResultsWriter::Impl {
  // Declared first so that it is destroyed last, after every dataset handle.
  Hid file;

  std::string h5_path;
  std::string xdmf_path;
  std::string h5_name;  // the file name the XDMF refers to (relative: it sits beside the .h5)
  std::string discs_xdmf_path;
  bool has_mesh = true;  // false: a DEM-only file (0 nodes, 0 elements), no FE snapshots
  int n_nodes = 0;
  int n_elements = 0;
  int nodes_per_element = 3;
  bool deflate = false;
  bool closed = false;

  Series time_series;
  Series energy;
  std::map<std::string, Series> probes;
  std::map<std::string, Series> sections;
  std::vector<double> snapshot_times;
  // The XDMF <Grid> of each snapshot, kept so that rewriting the file after snapshot k
  // formats one new grid rather than all k + 1.
  std::vector<std::string> xdmf_grids;

  // Discs (DEM). Present only once write_discs_initial ran.
  bool discs_written = false;
  std::vector<int> initial_ids_sorted;  // for the "is this an initial disc" check
  Series disc_time;
  std::size_t disc_snapshots = 0;
  std::vector<std::string> discs_xdmf_grids;
  // /dem_energy: created by the first append_dem_energy, which fixes the column names.
  bool dem_energy_started = false;
  std::vector<std::string> dem_energy_names;
  Series dem_energy;
  // /interface_loads: created by start_interface_loads. The times are a Series; the force rows
  // (2 P values each) are buffered beside them and written with them.
  bool interface_started = false;
  hsize_t interface_nodes = 0;   // P
  Series interface_times;        // t_start, t_end
  Hid interface_force;           // R x P x 2
  std::vector<double> interface_buffer;
  // /wall_load: created by start_wall_load.
  bool wall_load_started = false;
  Series wall_load;
  // /base_motion: created by start_base_motion.
  bool base_motion_started = false;
  Series base_motion;

  // Paths of the file and its XDMF companions (both constructors).
  void set_paths(const std::string& path_text) {
    h5_path = path_text;
    const std::filesystem::path path(path_text);
    h5_name = path.filename().string();
    xdmf_path = std::filesystem::path(path).replace_extension(".xdmf").string();
    discs_xdmf_path = (path.parent_path() / (path.stem().string() + "_discs.xdmf")).string();
  }

  // ---- error helpers ----------------------------------------------------------------------

  [[noreturn]] void fail(const std::string& action, const std::string& object) const {
    throw std::runtime_error("results file '" + h5_path + "': " + action + " " + object + ": " +
                             h5::error_text());
  }
  hid_t check_id(hid_t id, const char* action, const std::string& object) const {
    if (id < 0) fail(action, object);
    return id;
  }
  void check_status(herr_t status, const char* action, const std::string& object) const {
    if (status < 0) fail(action, object);
  }
  void close(Hid& handle, const std::string& object) const {
    check_status(handle.release(), "cannot close", object);
  }
  void require_open(const char* function) const {
    if (closed) {
      throw std::logic_error("results file '" + h5_path + "': " + function + " after close()");
    }
  }

  void require_mesh(const char* function) const {
    if (!has_mesh) {
      throw std::logic_error("results file '" + h5_path + "': " + function +
                             " on a file without FE mesh (a DEM-only scene)");
    }
  }

  // ---- HDF5 building blocks ----------------------------------------------------------------

  void create_group(const std::string& path) {
    Hid group(check_id(H5Gcreate2(file.get(), path.c_str(), H5P_DEFAULT, H5P_DEFAULT,
                                  H5P_DEFAULT),
                       "cannot create group", path),
              H5Gclose);
    close(group, path);
  }

  // Writes a contiguous dataset in one call; `data` is row-major with product(dims) values.
  void write_dataset(const std::string& path, hid_t file_type, hid_t memory_type,
                     const std::vector<hsize_t>& dims, const void* data) {
    Hid space(check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                       "cannot create dataspace for", path),
              H5Sclose);
    Hid dataset(check_id(H5Dcreate2(file.get(), path.c_str(), file_type, space.get(),
                                    H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         "cannot create dataset", path),
                H5Dclose);
    hsize_t count = 1;
    for (const hsize_t d : dims) count *= d;
    // HDF5 accepts a null buffer only for an empty selection; skip the call altogether then.
    if (count > 0) {
      check_status(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                   "cannot write dataset", path);
    }
    close(dataset, path);
    close(space, path);
  }

  void write_doubles(const std::string& path, const std::vector<hsize_t>& dims,
                     const double* data) {
    write_dataset(path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, data);
  }
  void write_ints(const std::string& path, const std::vector<hsize_t>& dims, const int* data) {
    write_dataset(path, H5T_STD_I32LE, H5T_NATIVE_INT, dims, data);
  }
  template <class Derived>
  void write_matrix(const std::string& path, const Eigen::MatrixBase<Derived>& matrix) {
    using Scalar = typename Derived::Scalar;
    const std::vector<hsize_t> dims{static_cast<hsize_t>(matrix.rows()),
                                    static_cast<hsize_t>(matrix.cols())};
    // Eigen stores column-major by default; HDF5 wants row-major.
    if constexpr (std::is_same_v<Scalar, double>) {
      const RowMajorXd rows = matrix;
      write_doubles(path, dims, rows.data());
    } else {
      static_assert(std::is_same_v<Scalar, int>, "only double and int matrices are written");
      const RowMajorXi rows = matrix;
      write_ints(path, dims, rows.data());
    }
  }

  // Variable-length UTF-8: h5py returns str for attributes and, with .asstr(), for datasets.
  Hid string_type(const std::string& object) const {
    Hid type(check_id(H5Tcopy(H5T_C_S1), "cannot create string type for", object), H5Tclose);
    check_status(H5Tset_size(type.get(), H5T_VARIABLE), "cannot size string type for", object);
    check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot set UTF-8 for", object);
    return type;
  }

  void write_attribute(hid_t object, const std::string& object_path, const std::string& name,
                       hid_t file_type, hid_t memory_type, const void* value) {
    const std::string where = object_path + " attribute " + name;
    Hid space(check_id(H5Screate(H5S_SCALAR), "cannot create dataspace for", where), H5Sclose);
    Hid attribute(check_id(H5Acreate2(object, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                      H5P_DEFAULT),
                           "cannot create", where),
                  H5Aclose);
    check_status(H5Awrite(attribute.get(), memory_type, value), "cannot write", where);
    close(attribute, where);
    close(space, where);
  }
  void write_attribute(hid_t object, const std::string& object_path, const std::string& name,
                       double value) {
    write_attribute(object, object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
  }
  void write_attribute(hid_t object, const std::string& object_path, const std::string& name,
                       int value) {
    write_attribute(object, object_path, name, H5T_STD_I32LE, H5T_NATIVE_INT, &value);
  }
  void write_attribute(hid_t object, const std::string& object_path, const std::string& name,
                       const std::string& value) {
    Hid type = string_type(object_path + " attribute " + name);
    const char* text = value.c_str();
    write_attribute(object, object_path, name, type.get(), type.get(), &text);
    close(type, object_path + " attribute " + name);
  }

  // 1D dataset of variable-length UTF-8 strings.
  void write_strings(const std::string& path, const std::vector<std::string>& values) {
    Hid type = string_type(path);
    std::vector<const char*> texts;
    texts.reserve(values.size());
    for (const std::string& value : values) texts.push_back(value.c_str());
    write_dataset(path, type.get(), type.get(), {static_cast<hsize_t>(values.size())},
                  texts.data());
    close(type, path);
  }

  // Opens an object by path to hang attributes on it.
  Hid open_object(const std::string& path) const {
    return Hid(check_id(H5Oopen(file.get(), path.c_str(), H5P_DEFAULT), "cannot open", path),
               H5Oclose);
  }

  // Creates empty extendible datasets group/name for each name (group "" = the root).
  Series create_series(const std::string& group, const std::vector<std::string>& names) {
    Series series;
    for (const std::string& name : names) {
      const std::string path = group + "/" + name;
      const hsize_t initial = 0;
      const hsize_t maximum = H5S_UNLIMITED;
      Hid space(check_id(H5Screate_simple(1, &initial, &maximum), "cannot create dataspace for",
                         path),
                H5Sclose);
      Hid properties(check_id(H5Pcreate(H5P_DATASET_CREATE),
                              "cannot create creation properties for", path),
                     H5Pclose);
      check_status(H5Pset_chunk(properties.get(), 1, &kChunkRows), "cannot set chunking for",
                   path);
      if (deflate) {
        check_status(H5Pset_deflate(properties.get(), kDeflateLevel),
                     "cannot set deflate for", path);
      }
      Hid dataset(check_id(H5Dcreate2(file.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                      H5P_DEFAULT, properties.get(), H5P_DEFAULT),
                           "cannot create dataset", path),
                  H5Dclose);
      close(properties, path);
      close(space, path);
      series.paths.push_back(path);
      series.datasets.push_back(std::move(dataset));
      series.columns.emplace_back();
    }
    return series;
  }

  void append_row(Series& series, std::initializer_list<double> values) {
    std::size_t i = 0;
    for (const double v : values) series.columns[i++].push_back(v);
    if (series.rows_buffered() >= kFlushRows) flush_series(series);
  }

  // Extends each dataset of the series and writes the buffered rows as one hyperslab.
  void flush_series(Series& series) {
    const hsize_t count = series.rows_buffered();
    if (count == 0) return;
    const hsize_t start = series.rows_written;
    const hsize_t new_size = start + count;
    for (std::size_t i = 0; i < series.datasets.size(); ++i) {
      const std::string& path = series.paths[i];
      const hid_t dataset = series.datasets[i].get();
      check_status(H5Dset_extent(dataset, &new_size), "cannot extend dataset", path);
      Hid file_space(check_id(H5Dget_space(dataset), "cannot get dataspace of", path),
                     H5Sclose);
      check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr,
                                       &count, nullptr),
                   "cannot select rows of", path);
      Hid memory_space(check_id(H5Screate_simple(1, &count, nullptr),
                                "cannot create dataspace for", path),
                       H5Sclose);
      check_status(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, memory_space.get(), file_space.get(),
                            H5P_DEFAULT, series.columns[i].data()),
                   "cannot append to dataset", path);
      close(memory_space, path);
      close(file_space, path);
    }
    series.rows_written = new_size;
    for (auto& column : series.columns) column.clear();
  }

  // The buffered rows of /interface_loads: force first, then the times (which count the rows).
  void flush_interface() {
    const hsize_t count = interface_times.rows_buffered();
    if (!interface_started || count == 0) return;
    const std::string path = "/interface_loads/force";
    const hsize_t start = interface_times.rows_written;
    const hsize_t size[3] = {start + count, interface_nodes, 2};
    check_status(H5Dset_extent(interface_force.get(), size), "cannot extend dataset", path);
    Hid file_space(check_id(H5Dget_space(interface_force.get()), "cannot get dataspace of", path),
                   H5Sclose);
    const hsize_t offset[3] = {start, 0, 0};
    const hsize_t block[3] = {count, interface_nodes, 2};
    check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset, nullptr, block,
                                     nullptr),
                 "cannot select rows of", path);
    Hid memory_space(check_id(H5Screate_simple(3, block, nullptr), "cannot create dataspace for",
                              path),
                     H5Sclose);
    check_status(H5Dwrite(interface_force.get(), H5T_NATIVE_DOUBLE, memory_space.get(),
                          file_space.get(), H5P_DEFAULT, interface_buffer.data()),
                 "cannot append to dataset", path);
    close(memory_space, path);
    close(file_space, path);
    interface_buffer.clear();
    flush_series(interface_times);
  }

  void flush_buffers() {
    flush_interface();
    flush_series(time_series);
    flush_series(energy);
    for (auto& [name, series] : probes) flush_series(series);
    for (auto& [name, series] : sections) flush_series(series);
    flush_series(wall_load);
    flush_series(base_motion);
    flush_series(disc_time);
    flush_series(dem_energy);
  }

  void close_series(Series& series) {
    for (std::size_t i = 0; i < series.datasets.size(); ++i) {
      close(series.datasets[i], series.paths[i]);
    }
  }

  // ---- reopening for a resumed run ---------------------------------------------------------

  bool exists(const std::string& path) const {
    // Every parent must exist before H5Lexists is asked about the child.
    std::size_t at = 0;
    while ((at = path.find('/', at + 1)) != std::string::npos) {
      const htri_t e = H5Lexists(file.get(), path.substr(0, at).c_str(), H5P_DEFAULT);
      if (e <= 0) return false;
    }
    return H5Lexists(file.get(), path.c_str(), H5P_DEFAULT) > 0;
  }

  std::vector<hsize_t> dims_of(const std::string& path) const {
    Hid dataset(check_id(H5Dopen2(file.get(), path.c_str(), H5P_DEFAULT), "cannot open", path),
                H5Dclose);
    Hid space(check_id(H5Dget_space(dataset.get()), "cannot get dataspace of", path), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) fail("cannot get the rank of", path);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
      fail("cannot get the dimensions of", path);
    return dims;
  }

  template <class T>
  std::vector<T> read_all(const std::string& path, hid_t memory_type) const {
    std::vector<hsize_t> dims = dims_of(path);
    hsize_t count = 1;
    for (hsize_t n : dims) count *= n;
    std::vector<T> out(count);
    if (count == 0) return out;
    Hid dataset(check_id(H5Dopen2(file.get(), path.c_str(), H5P_DEFAULT), "cannot open", path),
                H5Dclose);
    check_status(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                 "cannot read", path);
    return out;
  }

  std::string read_string_attribute(const std::string& object, const std::string& name) const {
    const std::string where = object + " attribute " + name;
    Hid attribute(check_id(H5Aopen_by_name(file.get(), object.c_str(), name.c_str(), H5P_DEFAULT,
                                           H5P_DEFAULT),
                           "cannot open", where),
                  H5Aclose);
    Hid type = string_type(where);
    char* text = nullptr;
    check_status(H5Aread(attribute.get(), type.get(), &text), "cannot read", where);
    std::string out = text != nullptr ? text : "";
    H5free_memory(text);
    return out;
  }

  std::vector<std::string> children(const std::string& group) const {
    std::vector<std::string> out;
    Hid g(check_id(H5Gopen2(file.get(), group.c_str(), H5P_DEFAULT), "cannot open group", group),
          H5Gclose);
    H5G_info_t info;
    check_status(H5Gget_info(g.get(), &info), "cannot list group", group);
    for (hsize_t k = 0; k < info.nlinks; ++k) {
      const ssize_t n = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr,
                                           0, H5P_DEFAULT);
      if (n < 0) fail("cannot list group", group);
      std::string name(static_cast<std::size_t>(n) + 1, '\0');
      if (H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(),
                             name.size(), H5P_DEFAULT) < 0)
        fail("cannot list group", group);
      name.resize(static_cast<std::size_t>(n));
      out.push_back(std::move(name));
    }
    return out;
  }

  void remove_link(const std::string& path) {
    check_status(H5Ldelete(file.get(), path.c_str(), H5P_DEFAULT), "cannot delete", path);
  }

  // Opens the datasets group/name of an existing series, which holds `rows` rows after the cut.
  Series open_series(const std::string& group, const std::vector<std::string>& names,
                     hsize_t rows) {
    Series series;
    for (const std::string& name : names) {
      const std::string path = group + "/" + name;
      Hid dataset(check_id(H5Dopen2(file.get(), path.c_str(), H5P_DEFAULT), "cannot open", path),
                  H5Dclose);
      check_status(H5Dset_extent(dataset.get(), &rows), "cannot cut dataset", path);
      series.paths.push_back(path);
      series.datasets.push_back(std::move(dataset));
      series.columns.emplace_back();
    }
    series.rows_written = rows;
    return series;
  }

  // Refuses to resume into the file (InputError), which is left as it was.
  [[noreturn]] void refuse_resume(const std::string& why) const {
    throw InputError("results file '" + h5_path + "': " + why + "; it was left as it is");
  }

  // The datasets of the checkpoint's series `group` (the dataset itself for /time and
  // /disc_time); refuses an unknown series, and /interface_loads/force shorter than `rows`.
  std::vector<std::string> checkpoint_series_paths(const std::string& group, std::uint64_t rows,
                                                   const ResultsPosition& at) const {
    std::vector<std::string> columns;
    if (group == "/energy") columns = kEnergyColumns;
    else if (group.rfind("/probes/", 0) == 0) columns = kProbeColumns;
    else if (group.rfind("/sections/", 0) == 0) columns = kSectionColumns;
    else if (group == "/dem_energy") {
      columns = {"t"};
      columns.insert(columns.end(), at.dem_energy_names.begin(), at.dem_energy_names.end());
    } else if (group == "/interface_loads") {
      columns = kInterfaceColumns;
      const std::string force = group + "/force";
      if (!exists(force)) refuse_resume(force + " is missing");
      const std::vector<hsize_t> dims = dims_of(force);
      if (dims.size() != 3 || dims[0] < rows)
        refuse_resume(force + " holds fewer rows than the checkpoint (" + std::to_string(rows) +
                      ")");
    } else if (group == "/wall_load") {
      columns = kWallLoadColumns;
    } else if (group == "/base_motion") {
      columns = kBaseMotionColumns;
    } else if (group != "/time" && group != "/disc_time") {
      refuse_resume("the checkpoint names an unknown series " + group);
    }
    std::vector<std::string> paths;
    if (columns.empty()) paths = {group};
    for (const auto& c : columns) paths.push_back(group + "/" + c);
    return paths;
  }

  // Checks the file (open read-only) against the checkpoint `at` of the scene `scene_sha256`:
  // its scene, mesh, series rows, snapshots and discs; reads the mesh sizes. Refuses before any
  // change, so a refusal leaves the file as it was.
  void check_resumable(const ResultsPosition& at, const std::string& scene_sha256) {
    try {
      if (!exists("/meta") || read_string_attribute("/meta", "scene_sha256") != scene_sha256)
        refuse_resume("/meta@scene_sha256 is not the checkpoint's scene: the file is from another "
                      "run");
      const std::vector<hsize_t> nodes = dims_of("/mesh/nodes");
      const std::vector<hsize_t> elements = dims_of("/mesh/elements");
      if (nodes.size() != 2 || elements.size() != 2) refuse_resume("/mesh is not a mesh");
      n_nodes = static_cast<int>(nodes[0]);
      n_elements = static_cast<int>(elements[0]);
      nodes_per_element = static_cast<int>(elements[1]);
      has_mesh = !(n_nodes == 0 && n_elements == 0);
      for (const auto& [group, rows] : at.series) {
        for (const auto& path : checkpoint_series_paths(group, rows, at)) {
          if (!exists(path)) refuse_resume(path + " is missing");
          const std::vector<hsize_t> dims = dims_of(path);
          if (dims.size() != 1 || dims[0] < rows)
            refuse_resume(path + " holds fewer rows than the checkpoint (" +
                          std::to_string(rows) + ")");
        }
      }
      for (std::uint64_t k = 0; k < at.snapshots; ++k)
        if (!exists("/snapshots/" + std::to_string(k)))
          refuse_resume("snapshot " + std::to_string(k) + " is missing");
      for (std::uint64_t k = 0; k < at.disc_snapshots; ++k)
        if (!exists("/disc_snapshots/" + std::to_string(k)))
          refuse_resume("disc snapshot " + std::to_string(k) + " is missing");
      if (at.discs_written && !exists("/discs/initial/id"))
        refuse_resume("/discs/initial is missing");
    } catch (const std::runtime_error& e) {
      if (dynamic_cast<const InputError*>(&e) != nullptr) throw;
      refuse_resume(std::string("cannot be read: ") + e.what());
    }
  }

  // The row count of each series the checkpoint names, by group.
  using RowCounts = std::map<std::string, std::uint64_t>;

  // Rows of series `group` at the checkpoint (0 when it names none).
  static std::uint64_t rows_at(const RowCounts& rows_of, const std::string& group) {
    const auto it = rows_of.find(group);
    return it == rows_of.end() ? std::uint64_t{0} : it->second;
  }

  // Deletes the children of `parent` (if it exists) that are not a number below `keep`.
  void remove_numbered_from(const std::string& parent, std::uint64_t keep) {
    if (!exists(parent)) return;
    for (const std::string& name : children(parent)) {
      std::uint64_t k = 0;
      const auto parsed = std::from_chars(name.data(), name.data() + name.size(), k);
      if (parsed.ec != std::errc() || parsed.ptr != name.data() + name.size() || k >= keep)
        remove_link(parent + "/" + name);
    }
  }

  // Cuts the time, energy, probe and section series and the FE snapshots back to the
  // checkpoint, deleting the probes and sections it does not name.
  void cut_fe_results(const ResultsPosition& at, const RowCounts& rows_of) {
    time_series = open_series("", {"time"}, rows_at(rows_of, "/time"));
    energy = open_series("/energy", kEnergyColumns, rows_at(rows_of, "/energy"));
    for (const std::string& name : children("/probes")) {
      const std::string group = "/probes/" + name;
      if (rows_of.count(group) == 0) remove_link(group);
      else probes.emplace(name, open_series(group, kProbeColumns, rows_at(rows_of, group)));
    }
    for (const std::string& name : children("/sections")) {
      const std::string group = "/sections/" + name;
      if (rows_of.count(group) == 0) remove_link(group);
      else sections.emplace(name, open_series(group, kSectionColumns, rows_at(rows_of, group)));
    }
    remove_numbered_from("/snapshots", at.snapshots);
    const std::vector<double> times = read_all<double>("/time", H5T_NATIVE_DOUBLE);
    for (std::uint64_t k = 0; k < at.snapshots; ++k) {
      snapshot_times.push_back(times.at(k));
      if (has_mesh) xdmf_grids.push_back(xdmf_snapshot_grid(k, times.at(k)));
    }
  }

  // Cuts the disc series and snapshots and /dem_energy back to the checkpoint (deleting
  // /dem_energy if it had not started).
  void cut_disc_results(const ResultsPosition& at, const RowCounts& rows_of) {
    discs_written = at.discs_written;
    if (at.discs_written) {
      initial_ids_sorted = read_all<int>("/discs/initial/id", H5T_NATIVE_INT);
      std::sort(initial_ids_sorted.begin(), initial_ids_sorted.end());
      disc_time = open_series("", {"disc_time"}, rows_at(rows_of, "/disc_time"));
      remove_numbered_from("/disc_snapshots", at.disc_snapshots);
      const std::vector<double> disc_times = read_all<double>("/disc_time", H5T_NATIVE_DOUBLE);
      for (std::uint64_t k = 0; k < at.disc_snapshots; ++k) {
        const std::vector<hsize_t> ids = dims_of("/disc_snapshots/" + std::to_string(k) + "/id");
        discs_xdmf_grids.push_back(xdmf_disc_grid(k, disc_times.at(k), ids.at(0)));
      }
      disc_snapshots = at.disc_snapshots;
    }
    dem_energy_started = at.dem_energy_started;
    if (at.dem_energy_started) {
      std::vector<std::string> names{"t"};
      names.insert(names.end(), at.dem_energy_names.begin(), at.dem_energy_names.end());
      dem_energy = open_series("/dem_energy", names, rows_at(rows_of, "/dem_energy"));
      dem_energy_names = at.dem_energy_names;
    } else if (exists("/dem_energy")) {
      remove_link("/dem_energy");
    }
  }

  // Cuts the series started on demand (/interface_loads, /wall_load, /base_motion) back to the
  // checkpoint, deleting those it does not name.
  void cut_started_series(const RowCounts& rows_of) {
    if (rows_of.count("/interface_loads") != 0) {
      const hsize_t kept = rows_at(rows_of, "/interface_loads");
      interface_times = open_series("/interface_loads", kInterfaceColumns, kept);
      const std::string path = "/interface_loads/force";
      interface_nodes = dims_of(path).at(1);
      interface_force = Hid(check_id(H5Dopen2(file.get(), path.c_str(), H5P_DEFAULT),
                                     "cannot open", path),
                            H5Dclose);
      const hsize_t size[3] = {kept, interface_nodes, 2};
      check_status(H5Dset_extent(interface_force.get(), size), "cannot cut dataset", path);
      interface_started = true;
    } else if (exists("/interface_loads")) {
      remove_link("/interface_loads");
    }
    if (rows_of.count("/wall_load") != 0) {
      wall_load = open_series("/wall_load", kWallLoadColumns, rows_at(rows_of, "/wall_load"));
      wall_load_started = true;
    } else if (exists("/wall_load")) {
      remove_link("/wall_load");
    }
    if (rows_of.count("/base_motion") != 0) {
      base_motion =
          open_series("/base_motion", kBaseMotionColumns, rows_at(rows_of, "/base_motion"));
      base_motion_started = true;
    } else if (exists("/base_motion")) {
      remove_link("/base_motion");
    }
  }

  // ---- XDMF ---------------------------------------------------------------------------------

  std::string data_item(const std::string& dataset, const std::string& dims, bool integer) const {
    std::string item = "<DataItem Dimensions=\"" + dims + "\" DataType=\"" +
                       (integer ? "Int\" Precision=\"4\"" : "Float\" Precision=\"8\"") +
                       " Format=\"HDF\">" + xml_escape(h5_name) + ":" + dataset + "</DataItem>";
    return item;
  }

  // Topology and Geometry are repeated in every step (not xi:include'd) because meshio's
  // TimeSeriesReader takes the mesh from the first step and ParaView reads each step alone.
  void append_mesh(std::ostringstream& out, const std::string& indent) const {
    const std::string n = std::to_string(n_nodes);
    const std::string e = std::to_string(n_elements);
    out << indent << "<Topology TopologyType=\""
        << (nodes_per_element == 3 ? "Triangle" : "Triangle_6") << "\" NumberOfElements=\"" << e
        << "\" NodesPerElement=\"" << nodes_per_element << "\">\n"
        << indent << "  "
        << data_item("/mesh/elements", e + " " + std::to_string(nodes_per_element), true) << "\n"
        << indent << "</Topology>\n"
        << indent << "<Geometry GeometryType=\"XY\">\n"
        << indent << "  " << data_item("/mesh/nodes", n + " 2", false) << "\n"
        << indent << "</Geometry>\n";
  }

  void append_attribute(std::ostringstream& out, const std::string& indent, std::size_t k,
                        const std::string& name, const char* type, const char* center,
                        const std::string& dims) const {
    out << indent << "<Attribute Name=\"" << name << "\" AttributeType=\"" << type
        << "\" Center=\"" << center << "\">\n"
        << indent << "  "
        << data_item("/snapshots/" + std::to_string(k) + "/" + name, dims, false) << "\n"
        << indent << "</Attribute>\n";
  }

  // The Uniform grid of snapshot k inside the temporal collection.
  std::string xdmf_snapshot_grid(std::size_t k, double time) const {
    const std::string n = std::to_string(n_nodes);
    const std::string e = std::to_string(n_elements);
    const std::string in = "        ";
    std::ostringstream out;
    out << "      <Grid Name=\"snapshot_" << k << "\" GridType=\"Uniform\">\n"
        << in << "<Time Value=\"" << format_double(time) << "\"/>\n";
    append_mesh(out, in);
    append_attribute(out, in, k, "displacement", "Vector", "Node", n + " 2");
    append_attribute(out, in, k, "velocity", "Vector", "Node", n + " 2");
    append_attribute(out, in, k, "von_mises_nodal", "Scalar", "Node", n);
    // Three components (sxx, syy, sxy) as one Vector: both readers take it as an n x 3 array.
    append_attribute(out, in, k, "stress_nodal", "Vector", "Node", n + " 3");
    append_attribute(out, in, k, "stress", "Vector", "Cell", e + " 3");
    out << "      </Grid>\n";
    return out.str();
  }

  std::string xdmf_text() const {
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
        << "<Xdmf Version=\"3.0\">\n"
        << "  <Domain>\n";
    if (xdmf_grids.empty()) {
      // No step yet: one plain grid, which meshio.read() and ParaView open as a static mesh.
      out << "    <Grid Name=\"mesh\" GridType=\"Uniform\">\n";
      append_mesh(out, "      ");
      out << "    </Grid>\n";
    } else {
      out << "    <Grid Name=\"snapshots\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
      for (const std::string& grid : xdmf_grids) out << grid;
      out << "    </Grid>\n";
    }
    out << "  </Domain>\n"
        << "</Xdmf>\n";
    return out.str();
  }

  // Write-then-rename so that a reader polling the file never sees a half-written document.
  static void write_text_atomically(const std::string& path, const std::string& text) {
    const std::string temp_path = path + ".tmp";
    {
      std::ofstream out(temp_path, std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write XDMF file '" + temp_path + "'");
      out << text;
      out.close();
      if (!out) throw std::runtime_error("cannot write XDMF file '" + temp_path + "'");
    }
    std::error_code error;
    std::filesystem::rename(temp_path, path, error);
    if (error) {
      throw std::runtime_error("cannot rename '" + temp_path + "' to XDMF file '" + path +
                               "': " + error.message());
    }
  }
  void write_xdmf() const { write_text_atomically(xdmf_path, xdmf_text()); }

  // ---- discs XDMF -----------------------------------------------------------------------------

  // Snapshot k of the discs as a point cloud. meshio needs exactly one DataItem in a Topology,
  // hence the explicit Polyvertex connectivity `vertex` (0..m-1). `position` is also given as a
  // point attribute because meshio's TimeSeriesReader takes the points from the first step only.
  std::string xdmf_disc_grid(std::size_t k, double time, std::size_t m) const {
    const std::string n = std::to_string(m);
    const std::string group = "/disc_snapshots/" + std::to_string(k) + "/";
    const std::string in = "        ";
    std::ostringstream out;
    out << "      <Grid Name=\"disc_snapshot_" << k << "\" GridType=\"Uniform\">\n"
        << in << "<Time Value=\"" << format_double(time) << "\"/>\n"
        << in << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
        << "\" NodesPerElement=\"1\">\n"
        << in << "  " << data_item(group + "vertex", n, true) << "\n"
        << in << "</Topology>\n"
        << in << "<Geometry GeometryType=\"XY\">\n"
        << in << "  " << data_item(group + "position", n + " 2", false) << "\n"
        << in << "</Geometry>\n";
    const auto attribute = [&](const char* name, const char* type, const std::string& dims,
                               bool integer) {
      out << in << "<Attribute Name=\"" << name << "\" AttributeType=\"" << type
          << "\" Center=\"Node\">\n"
          << in << "  " << data_item(group + name, dims, integer) << "\n"
          << in << "</Attribute>\n";
    };
    attribute("radius", "Scalar", n, false);
    attribute("velocity", "Vector", n + " 2", false);
    attribute("omega", "Scalar", n, false);
    attribute("theta", "Scalar", n, false);
    attribute("id", "Scalar", n, true);
    attribute("position", "Vector", n + " 2", false);
    out << "      </Grid>\n";
    return out.str();
  }

  void write_discs_xdmf() const {
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
        << "<Xdmf Version=\"3.0\">\n"
        << "  <Domain>\n"
        << "    <Grid Name=\"discs\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const std::string& grid : discs_xdmf_grids) out << grid;
    out << "    </Grid>\n"
        << "  </Domain>\n"
        << "</Xdmf>\n";
    write_text_atomically(discs_xdmf_path, out.str());
  }

  // ---- content ------------------------------------------------------------------------------

  void write_meta(const ResultsMeta& meta) {
    create_group("/meta");
    Hid group = open_object("/meta");
    write_attribute(group.get(), "/meta", "program_version", meta.program_version);
    write_attribute(group.get(), "/meta", "scene_sha256", meta.scene_sha256);
    write_attribute(group.get(), "/meta", "scene_path", meta.scene_path);
    write_attribute(group.get(), "/meta", "scene_dir", meta.scene_dir);
    write_attribute(group.get(), "/meta", "units", std::string("SI"));
    write_attribute(group.get(), "/meta", "plane", meta.plane);
    write_attribute(group.get(), "/meta", "thickness", meta.thickness);
    write_attribute(group.get(), "/meta", "created", utc_now_iso8601());
    close(group, "/meta");

    const std::string path = "/meta/scene_text";
    Hid type = string_type(path);
    const char* text = meta.scene_text.c_str();
    Hid space(check_id(H5Screate(H5S_SCALAR), "cannot create dataspace for", path), H5Sclose);
    Hid dataset(check_id(H5Dcreate2(file.get(), path.c_str(), type.get(), space.get(),
                                    H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                         "cannot create dataset", path),
                H5Dclose);
    check_status(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text),
                 "cannot write dataset", path);
    close(dataset, path);
    close(space, path);
    close(type, path);
  }

  void write_mesh(const FeMesh& mesh) {
    create_group("/mesh");
    write_matrix("/mesh/nodes", mesh.nodes);
    if (has_mesh) {
      write_matrix("/mesh/elements", mesh.elements);
    } else {
      // DEM-only: 0 x npe, whatever the column count of the (empty) matrix passed in.
      write_matrix("/mesh/elements", Eigen::MatrixXi(0, mesh.nodes_per_element()));
    }
    {
      Hid elements = open_object("/mesh/elements");
      write_attribute(elements.get(), "/mesh/elements", "order", mesh.order);
      close(elements, "/mesh/elements");
    }
    create_group("/mesh/node_sets");
    for (const auto& [name, nodes] : mesh.node_sets) {
      write_ints("/mesh/node_sets/" + name, {static_cast<hsize_t>(nodes.size())}, nodes.data());
    }
    create_group("/mesh/edge_sets");
    for (const auto& [name, edges] : mesh.edge_sets) {
      write_matrix("/mesh/edge_sets/" + name, edges);
    }
  }
};

// ---- public interface ---------------------------------------------------------------------

ResultsWriter::ResultsWriter(const std::string& h5_path, const ResultsMeta& meta,
                             const FeMesh& mesh)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.set_paths(h5_path);
  const std::filesystem::path path(h5_path);
  if (d.xdmf_path == h5_path) {
    throw InputError("results file '" + h5_path +
                     "': the name must not end in .xdmf (the XDMF file is written beside it)");
  }
  std::filesystem::path folder = path.parent_path();
  if (folder.empty()) folder = ".";
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw InputError("results file '" + h5_path + "': folder '" + folder.string() +
                     "' does not exist");
  }

  // No nodes and no elements: a scene with discs only.
  d.has_mesh = !(mesh.n_nodes() == 0 && mesh.n_elements() == 0);
  if (d.has_mesh && mesh.elements.cols() != mesh.nodes_per_element()) {
    throw std::invalid_argument("results file '" + h5_path + "': mesh has order " +
                                std::to_string(mesh.order) + " but elements have " +
                                std::to_string(mesh.elements.cols()) + " columns");
  }
  for (const auto& [name, nodes] : mesh.node_sets) check_object_name(name, "node set");
  for (const auto& [name, edges] : mesh.edge_sets) check_object_name(name, "edge set");
  d.n_nodes = mesh.n_nodes();
  d.n_elements = mesh.n_elements();
  d.nodes_per_element = mesh.nodes_per_element();

  // Errors are reported through exceptions; HDF5 printing its stack to stderr as well would
  // only duplicate them (this switch is process-wide, and only this file uses HDF5).
  if (H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) < 0) {
    throw std::runtime_error("results file '" + h5_path + "': cannot configure HDF5 errors");
  }

  const hid_t file = H5Fcreate(h5_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) {
    // The folder exists, so this is permissions, a directory in the way or a file locked by
    // another process: all things the user can fix.
    throw InputError("results file '" + h5_path + "': cannot create it: " + h5::error_text());
  }
  d.file = Hid(file, H5Fclose);

  // Deflate is optional in HDF5 builds; without it the datasets are just chunked.
  const htri_t deflate = H5Zfilter_avail(H5Z_FILTER_DEFLATE);
  if (deflate < 0) d.fail("cannot query the deflate filter for", "/");
  d.deflate = deflate > 0;

  d.write_meta(meta);
  d.write_mesh(mesh);
  d.time_series = d.create_series("", {"time"});
  d.create_group("/snapshots");
  d.create_group("/probes");
  d.create_group("/sections");
  d.create_group("/energy");
  d.energy = d.create_series("/energy", kEnergyColumns);
  d.check_status(H5Fflush(d.file.get(), H5F_SCOPE_LOCAL), "cannot flush", "/");
  // Companions left by an earlier run under this name would describe datasets this file does
  // not have (yet): the FE XDMF of a DEM-only file, and the discs XDMF before a disc snapshot.
  const auto remove_stale = [&](const std::string& stale) {
    std::error_code remove_error;
    std::filesystem::remove(stale, remove_error);
    if (remove_error) {
      throw InputError("results file '" + h5_path + "': cannot remove the stale file '" + stale +
                       "': " + remove_error.message());
    }
  };
  remove_stale(d.discs_xdmf_path);
  if (d.has_mesh) {
    d.write_xdmf();
  } else {
    remove_stale(d.xdmf_path);
    d.xdmf_path.clear();
  }
}

ResultsWriter::ResultsWriter(const std::string& h5_path, const ResultsPosition& at,
                             const std::string& scene_sha256)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.set_paths(h5_path);
  if (H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) < 0) {
    throw std::runtime_error("results file '" + h5_path + "': cannot configure HDF5 errors");
  }
  std::error_code fs_error;
  if (!std::filesystem::is_regular_file(h5_path, fs_error))
    throw InputError("results file '" + h5_path + "': missing (the run to resume wrote it)");
  // Read-only for the checks, so that a refusal leaves the file's bytes as they were.
  const hid_t file = H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0)
    throw InputError("results file '" + h5_path + "': cannot open it: " + h5::error_text());
  d.file = Hid(file, H5Fclose);
  // Everything is checked before the first change, so a refusal leaves the file as it was.
  d.check_resumable(at, scene_sha256);

  d.close(d.file, "/");
  const hid_t writable = H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (writable < 0)
    throw InputError("results file '" + h5_path + "': cannot open it for writing: " +
                     h5::error_text());
  d.file = Hid(writable, H5Fclose);
  const htri_t deflate = H5Zfilter_avail(H5Z_FILTER_DEFLATE);
  if (deflate < 0) d.fail("cannot query the deflate filter for", "/");
  d.deflate = deflate > 0;

  // Cut: series to their rows, later snapshots and series deleted.
  const Impl::RowCounts rows_of(at.series.begin(), at.series.end());
  d.cut_fe_results(at, rows_of);
  d.cut_disc_results(at, rows_of);
  d.cut_started_series(rows_of);
  d.check_status(H5Fflush(d.file.get(), H5F_SCOPE_LOCAL), "cannot flush", "/");
  if (d.has_mesh) d.write_xdmf();
  else d.xdmf_path.clear();
  if (d.disc_snapshots > 0) {
    d.write_discs_xdmf();
  } else {
    std::error_code remove_error;
    std::filesystem::remove(d.discs_xdmf_path, remove_error);
  }
}

ResultsPosition ResultsWriter::position() {
  Impl& d = *impl_;
  d.require_open("position");
  flush();
  ResultsPosition p;
  p.snapshots = d.snapshot_times.size();
  p.disc_snapshots = d.disc_snapshots;
  p.discs_written = d.discs_written;
  p.dem_energy_started = d.dem_energy_started;
  p.dem_energy_names = d.dem_energy_names;
  p.series.emplace_back("/time", d.time_series.rows_written);
  p.series.emplace_back("/energy", d.energy.rows_written);
  for (const auto& [name, series] : d.probes)
    p.series.emplace_back("/probes/" + name, series.rows_written);
  for (const auto& [name, series] : d.sections)
    p.series.emplace_back("/sections/" + name, series.rows_written);
  if (d.discs_written) p.series.emplace_back("/disc_time", d.disc_time.rows_written);
  if (d.dem_energy_started) p.series.emplace_back("/dem_energy", d.dem_energy.rows_written);
  if (d.interface_started)
    p.series.emplace_back("/interface_loads", d.interface_times.rows_written);
  if (d.wall_load_started) p.series.emplace_back("/wall_load", d.wall_load.rows_written);
  if (d.base_motion_started)
    p.series.emplace_back("/base_motion", d.base_motion.rows_written);
  return p;
}

ResultsWriter::~ResultsWriter() {
  if (!impl_ || impl_->closed) return;
  try {
    close();
  } catch (const std::exception& e) {
    // A destructor must not throw; say what was lost rather than lose it silently.
    std::cerr << "impactwall: error while closing results: " << e.what() << "\n";
  }
}

void ResultsWriter::write_modes(const std::vector<double>& frequencies_hz,
                                const std::vector<Eigen::MatrixX2d>& shapes) {
  Impl& d = *impl_;
  d.require_open("write_modes");
  d.require_mesh("write_modes");
  if (frequencies_hz.size() != shapes.size()) {
    throw std::invalid_argument("results file '" + d.h5_path + "': write_modes got " +
                                std::to_string(frequencies_hz.size()) + " frequencies and " +
                                std::to_string(shapes.size()) + " shapes");
  }
  const auto n = static_cast<std::size_t>(d.n_nodes);
  std::vector<double> flat;
  flat.reserve(shapes.size() * n * 2);
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    if (static_cast<std::size_t>(shapes[k].rows()) != n) {
      throw std::invalid_argument("results file '" + d.h5_path + "': mode shape " +
                                  std::to_string(k) + " has " +
                                  std::to_string(shapes[k].rows()) + " rows, the mesh has " +
                                  std::to_string(n) + " nodes");
    }
    for (std::size_t i = 0; i < n; ++i) {
      flat.push_back(shapes[k](static_cast<Eigen::Index>(i), 0));
      flat.push_back(shapes[k](static_cast<Eigen::Index>(i), 1));
    }
  }
  // A second call fails in H5Gcreate2 ("/modes" exists) and throws std::runtime_error.
  d.create_group("/modes");
  d.write_doubles("/modes/frequencies_Hz", {frequencies_hz.size()}, frequencies_hz.data());
  d.write_doubles("/modes/shapes", {shapes.size(), n, 2}, flat.data());
  // Modes come before a long transient; make sure they survive an interruption.
  d.check_status(H5Fflush(d.file.get(), H5F_SCOPE_LOCAL), "cannot flush", "/modes");
}

void ResultsWriter::write_snapshot(double time, const Eigen::MatrixX2d& displacement,
                                   const Eigen::MatrixX2d& velocity,
                                   const Eigen::MatrixX3d& element_stress,
                                   const Eigen::MatrixX3d& nodal_stress,
                                   const Eigen::VectorXd& von_mises_nodal) {
  Impl& d = *impl_;
  d.require_open("write_snapshot");
  d.require_mesh("write_snapshot");
  const auto check_rows = [&](const char* what, Eigen::Index rows, int expected,
                              const char* per) {
    if (rows != expected) {
      throw std::invalid_argument("results file '" + d.h5_path + "': snapshot " + what +
                                  " has " + std::to_string(rows) + " rows, expected " +
                                  std::to_string(expected) + " (one per " + per + ")");
    }
  };
  check_rows("displacement", displacement.rows(), d.n_nodes, "node");
  check_rows("velocity", velocity.rows(), d.n_nodes, "node");
  check_rows("stress", element_stress.rows(), d.n_elements, "element");
  check_rows("stress_nodal", nodal_stress.rows(), d.n_nodes, "node");
  check_rows("von_mises_nodal", von_mises_nodal.rows(), d.n_nodes, "node");
  if (!std::isfinite(time)) {
    throw std::invalid_argument("results file '" + d.h5_path + "': snapshot time is not finite");
  }

  const std::size_t k = d.snapshot_times.size();
  const std::string group_path = "/snapshots/" + std::to_string(k);
  d.create_group(group_path);
  {
    Hid group = d.open_object(group_path);
    d.write_attribute(group.get(), group_path, "time", time);
    d.close(group, group_path);
  }
  d.write_matrix(group_path + "/displacement", displacement);
  d.write_matrix(group_path + "/velocity", velocity);
  d.write_matrix(group_path + "/stress", element_stress);
  d.write_matrix(group_path + "/stress_nodal", nodal_stress);
  d.write_doubles(group_path + "/von_mises_nodal", {static_cast<hsize_t>(d.n_nodes)},
                  von_mises_nodal.data());
  d.append_row(d.time_series, {time});
  d.snapshot_times.push_back(time);
  d.xdmf_grids.push_back(d.xdmf_snapshot_grid(k, time));
  flush();
  d.write_xdmf();
}

void ResultsWriter::add_probe(const std::string& name, double x, double y, int node) {
  Impl& d = *impl_;
  d.require_open("add_probe");
  check_object_name(name, "probe");
  if (d.probes.count(name) != 0) {
    throw std::invalid_argument("results file '" + d.h5_path + "': probe '" + name +
                                "' added twice");
  }
  const std::string path = "/probes/" + name;
  d.create_group(path);
  {
    Hid group = d.open_object(path);
    d.write_attribute(group.get(), path, "x", x);
    d.write_attribute(group.get(), path, "y", y);
    d.write_attribute(group.get(), path, "node", node);
    d.close(group, path);
  }
  d.probes.emplace(name,
                   d.create_series(path, kProbeColumns));
}

void ResultsWriter::append_probe(const std::string& name, double time, double sxx, double syy,
                                 double sxy, double von_mises) {
  Impl& d = *impl_;
  d.require_open("append_probe");
  const auto it = d.probes.find(name);
  if (it == d.probes.end()) {
    throw std::invalid_argument("results file '" + d.h5_path + "': append_probe: unknown probe '" +
                                name + "' (call add_probe first)");
  }
  d.append_row(it->second, {time, sxx, syy, sxy, von_mises});
}

void ResultsWriter::add_section(const std::string& name) {
  Impl& d = *impl_;
  d.require_open("add_section");
  check_object_name(name, "section");
  if (d.sections.count(name) != 0) {
    throw std::invalid_argument("results file '" + d.h5_path + "': section '" + name +
                                "' added twice");
  }
  const std::string path = "/sections/" + name;
  d.create_group(path);
  d.sections.emplace(name, d.create_series(path, kSectionColumns));
}

void ResultsWriter::append_section(const std::string& name, double time, double normal,
                                   double shear, double moment) {
  Impl& d = *impl_;
  d.require_open("append_section");
  const auto it = d.sections.find(name);
  if (it == d.sections.end()) {
    throw std::invalid_argument("results file '" + d.h5_path +
                                "': append_section: unknown section '" + name +
                                "' (call add_section first)");
  }
  d.append_row(it->second, {time, normal, shear, moment});
}

void ResultsWriter::append_energy(double time, double kinetic, double strain,
                                  double external_work, double damping_dissipated) {
  Impl& d = *impl_;
  d.require_open("append_energy");
  d.append_row(d.energy, {time, kinetic, strain, external_work, damping_dissipated});
}

void ResultsWriter::flush() {
  Impl& d = *impl_;
  d.require_open("flush");
  d.flush_buffers();
  d.check_status(H5Fflush(d.file.get(), H5F_SCOPE_LOCAL), "cannot flush", "/");
}

void ResultsWriter::close() {
  Impl& d = *impl_;
  if (d.closed) return;
  d.closed = true;
  // Flush first, but release every handle even if that fails, so the file is not left open.
  std::exception_ptr first_error;
  try {
    d.flush_buffers();
  } catch (...) {
    first_error = std::current_exception();
  }
  try {
    d.close_series(d.time_series);
    d.close_series(d.energy);
    for (auto& [name, series] : d.probes) d.close_series(series);
    for (auto& [name, series] : d.sections) d.close_series(series);
    d.close_series(d.disc_time);
    d.close_series(d.dem_energy);
    d.close_series(d.interface_times);
    d.close_series(d.wall_load);
    d.close_series(d.base_motion);
    d.close(d.interface_force, "/interface_loads/force");
    d.close(d.file, "/");
  } catch (...) {
    if (!first_error) first_error = std::current_exception();
  }
  if (first_error) std::rethrow_exception(first_error);
}

// ---- discs (DEM) ----------------------------------------------------------------------------

void ResultsWriter::write_discs_initial(const std::vector<int>& ids,
                                        std::span<const double> radius,
                                        std::span<const int> material,
                                        const std::vector<std::string>& material_names,
                                        double thickness) {
  Impl& d = *impl_;
  d.require_open("write_discs_initial");
  const std::string where = "results file '" + d.h5_path + "': write_discs_initial: ";
  if (d.discs_written) throw std::logic_error(where + "called twice");
  if (radius.size() != ids.size() || material.size() != ids.size()) {
    throw std::invalid_argument(where + std::to_string(ids.size()) + " ids, " +
                                std::to_string(radius.size()) + " radii and " +
                                std::to_string(material.size()) +
                                " materials (one of each per disc)");
  }
  if (!(std::isfinite(thickness) && thickness > 0)) {
    throw std::invalid_argument(where + "thickness " + format_double(thickness) +
                                " is not a finite value > 0");
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (!(std::isfinite(radius[i]) && radius[i] > 0)) {
      throw std::invalid_argument(where + "disc " + std::to_string(ids[i]) + " has radius " +
                                  format_double(radius[i]) + ", not a finite value > 0");
    }
    if (material[i] < 0 || static_cast<std::size_t>(material[i]) >= material_names.size()) {
      throw std::invalid_argument(where + "disc " + std::to_string(ids[i]) + " has material " +
                                  std::to_string(material[i]) + ", outside the " +
                                  std::to_string(material_names.size()) + " material names");
    }
  }
  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  if (const auto repeated = std::adjacent_find(sorted.begin(), sorted.end());
      repeated != sorted.end()) {
    throw std::invalid_argument(where + "disc id " + std::to_string(*repeated) +
                                " appears twice");
  }

  const hsize_t n = ids.size();
  d.create_group("/discs");
  d.create_group("/discs/initial");
  {
    Hid group = d.open_object("/discs/initial");
    d.write_attribute(group.get(), "/discs/initial", "thickness", thickness);
    d.close(group, "/discs/initial");
  }
  d.write_ints("/discs/initial/id", {n}, ids.data());
  d.write_doubles("/discs/initial/radius", {n}, radius.data());
  d.write_ints("/discs/initial/material", {n}, material.data());
  d.write_strings("/discs/materials", material_names);
  d.create_group("/disc_snapshots");
  d.disc_time = d.create_series("", {"disc_time"});
  d.initial_ids_sorted = std::move(sorted);
  d.discs_written = true;
  d.check_status(H5Fflush(d.file.get(), H5F_SCOPE_LOCAL), "cannot flush", "/discs");
}

void ResultsWriter::write_disc_snapshot(double time, const std::vector<int>& ids,
                                        std::span<const double> x, std::span<const double> y,
                                        std::span<const double> vx, std::span<const double> vy,
                                        std::span<const double> theta,
                                        std::span<const double> omega,
                                        std::span<const double> radius) {
  Impl& d = *impl_;
  d.require_open("write_disc_snapshot");
  const std::string where = "results file '" + d.h5_path + "': write_disc_snapshot: ";
  if (!d.discs_written) throw std::logic_error(where + "call write_discs_initial first");
  const std::pair<const char*, std::size_t> sizes[] = {
      {"x", x.size()},         {"y", y.size()},         {"vx", vx.size()},
      {"vy", vy.size()},       {"theta", theta.size()}, {"omega", omega.size()},
      {"radius", radius.size()}};
  for (const auto& [name, size] : sizes) {
    if (size != ids.size()) {
      throw std::invalid_argument(where + name + " has " + std::to_string(size) +
                                  " entries, ids has " + std::to_string(ids.size()) +
                                  " (one per disc)");
    }
  }
  if (!std::isfinite(time)) throw std::invalid_argument(where + "time is not finite");
  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (i > 0 && sorted[i] == sorted[i - 1]) {
      throw std::invalid_argument(where + "disc id " + std::to_string(sorted[i]) +
                                  " appears twice");
    }
    if (!std::binary_search(d.initial_ids_sorted.begin(), d.initial_ids_sorted.end(),
                            sorted[i])) {
      throw std::invalid_argument(where + "disc id " + std::to_string(sorted[i]) +
                                  " is not one of the ids given to write_discs_initial");
    }
  }

  const std::size_t m = ids.size();
  std::vector<double> position(2 * m), velocity(2 * m);
  std::vector<int> vertex(m);
  for (std::size_t i = 0; i < m; ++i) {
    position[2 * i] = x[i];
    position[2 * i + 1] = y[i];
    velocity[2 * i] = vx[i];
    velocity[2 * i + 1] = vy[i];
    vertex[i] = static_cast<int>(i);
  }
  const std::size_t k = d.disc_snapshots;
  const std::string group_path = "/disc_snapshots/" + std::to_string(k);
  d.create_group(group_path);
  {
    Hid group = d.open_object(group_path);
    d.write_attribute(group.get(), group_path, "time", time);
    d.close(group, group_path);
  }
  const hsize_t rows = m;
  d.write_ints(group_path + "/id", {rows}, ids.data());
  d.write_doubles(group_path + "/position", {rows, 2}, position.data());
  d.write_doubles(group_path + "/velocity", {rows, 2}, velocity.data());
  d.write_doubles(group_path + "/theta", {rows}, theta.data());
  d.write_doubles(group_path + "/omega", {rows}, omega.data());
  d.write_doubles(group_path + "/radius", {rows}, radius.data());
  d.write_ints(group_path + "/vertex", {rows}, vertex.data());
  d.append_row(d.disc_time, {time});
  d.disc_snapshots = k + 1;
  d.discs_xdmf_grids.push_back(d.xdmf_disc_grid(k, time, m));
  flush();
  d.write_discs_xdmf();
}

void ResultsWriter::append_dem_energy(double time,
                                      const std::vector<std::pair<std::string, double>>& columns) {
  Impl& d = *impl_;
  d.require_open("append_dem_energy");
  const std::string where = "results file '" + d.h5_path + "': append_dem_energy: ";
  if (!d.dem_energy_started) {
    std::vector<std::string> names;
    for (const auto& [name, value] : columns) {
      if (name.empty() || name == "." || name == "t" || name.find('/') != std::string::npos) {
        throw std::invalid_argument(where + "column name '" + name +
                                    "' is not allowed (non-empty, not '.' or 't', no '/')");
      }
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        throw std::invalid_argument(where + "column '" + name + "' given twice");
      }
      names.push_back(name);
    }
    std::vector<std::string> datasets{"t"};
    datasets.insert(datasets.end(), names.begin(), names.end());
    d.create_group("/dem_energy");
    d.dem_energy = d.create_series("/dem_energy", datasets);
    d.dem_energy_names = std::move(names);
    d.dem_energy_started = true;
  } else {
    bool same = columns.size() == d.dem_energy_names.size();
    for (std::size_t i = 0; same && i < columns.size(); ++i) {
      same = columns[i].first == d.dem_energy_names[i];
    }
    if (!same) {
      std::string expected, got;
      for (const std::string& name : d.dem_energy_names) expected += " " + name;
      for (const auto& column : columns) got += " " + column.first;
      throw std::invalid_argument(where + "columns (" + got + " ) differ from those of the "
                                  "first call (" + expected + " ), names and order must match");
    }
  }
  Series& series = d.dem_energy;
  series.columns[0].push_back(time);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    series.columns[i + 1].push_back(columns[i].second);
  }
  if (series.rows_buffered() >= kFlushRows) d.flush_series(series);
}

// ---- interface loads (FE-DEM coupling) ------------------------------------------------------

void ResultsWriter::start_interface_loads(const std::vector<int>& nodes, int every, double dt) {
  Impl& d = *impl_;
  d.require_open("start_interface_loads");
  d.require_mesh("start_interface_loads");
  const std::string where = "results file '" + d.h5_path + "': start_interface_loads: ";
  if (d.interface_started) throw std::logic_error(where + "called twice");
  if (nodes.empty()) throw std::invalid_argument(where + "no nodes to record");
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i] < 0 || nodes[i] >= d.n_nodes || (i > 0 && nodes[i] <= nodes[i - 1]))
      throw std::invalid_argument(where + "the nodes must be ascending mesh nodes (node " +
                                  std::to_string(nodes[i]) + " at position " +
                                  std::to_string(i) + ")");
  if (every < 1) throw std::invalid_argument(where + "every must be >= 1");
  if (!(std::isfinite(dt) && dt > 0))
    throw std::invalid_argument(where + "dt " + format_double(dt) + " is not a finite value > 0");

  const std::string group = "/interface_loads";
  d.create_group(group);
  {
    Hid g = d.open_object(group);
    d.write_attribute(g.get(), group, "every", every);
    d.write_attribute(g.get(), group, "dt", dt);
    d.close(g, group);
  }
  const hsize_t p = nodes.size();
  d.write_ints(group + "/nodes", {p}, nodes.data());
  d.interface_times = d.create_series(group, kInterfaceColumns);
  // R x P x 2, extendible in R, in chunks of about 256 KiB.
  const std::string path = group + "/force";
  const hsize_t initial[3] = {0, p, 2};
  const hsize_t maximum[3] = {H5S_UNLIMITED, p, 2};
  const hsize_t chunk[3] = {std::max<hsize_t>(1, 32768 / (2 * p)), p, 2};
  Hid space(d.check_id(H5Screate_simple(3, initial, maximum), "cannot create dataspace for", path),
            H5Sclose);
  Hid properties(d.check_id(H5Pcreate(H5P_DATASET_CREATE),
                            "cannot create creation properties for", path),
                 H5Pclose);
  d.check_status(H5Pset_chunk(properties.get(), 3, chunk), "cannot set chunking for", path);
  if (d.deflate)
    d.check_status(H5Pset_deflate(properties.get(), kDeflateLevel), "cannot set deflate for", path);
  d.interface_force = Hid(d.check_id(H5Dcreate2(d.file.get(), path.c_str(), H5T_IEEE_F64LE,
                                                space.get(), H5P_DEFAULT, properties.get(),
                                                H5P_DEFAULT),
                                     "cannot create dataset", path),
                          H5Dclose);
  d.close(properties, path);
  d.close(space, path);
  d.interface_nodes = p;
  d.interface_started = true;
}

void ResultsWriter::append_interface_loads(double t_start, double t_end,
                                           std::span<const double> force) {
  Impl& d = *impl_;
  d.require_open("append_interface_loads");
  const std::string where = "results file '" + d.h5_path + "': append_interface_loads: ";
  if (!d.interface_started) throw std::logic_error(where + "call start_interface_loads first");
  if (force.size() != 2 * d.interface_nodes)
    throw std::invalid_argument(where + std::to_string(force.size()) + " values, expected " +
                                std::to_string(2 * d.interface_nodes) +
                                " (x and y of each recorded node)");
  if (!(t_end > t_start))
    throw std::invalid_argument(where + "t_end " + format_double(t_end) + " is not after t_start " +
                                format_double(t_start));
  d.interface_times.columns[0].push_back(t_start);
  d.interface_times.columns[1].push_back(t_end);
  d.interface_buffer.insert(d.interface_buffer.end(), force.begin(), force.end());
  if (d.interface_times.rows_buffered() >= kFlushRows) d.flush_interface();
}

const std::string& ResultsWriter::h5_path() const { return impl_->h5_path; }
const std::string& ResultsWriter::xdmf_path() const { return impl_->xdmf_path; }
const std::string& ResultsWriter::discs_xdmf_path() const { return impl_->discs_xdmf_path; }


void ResultsWriter::start_wall_load() {
  Impl& d = *impl_;
  d.require_open("start_wall_load");
  if (d.wall_load_started)
    throw std::logic_error("results file '" + d.h5_path + "': start_wall_load: called twice");
  d.create_group("/wall_load");
  d.wall_load = d.create_series("/wall_load", kWallLoadColumns);
  d.wall_load_started = true;
}

void ResultsWriter::append_wall_load(double t_start, double t_end, double fx, double fy,
                                     double y_fx, double x_fy) {
  Impl& d = *impl_;
  d.require_open("append_wall_load");
  const std::string where = "results file '" + d.h5_path + "': append_wall_load: ";
  if (!d.wall_load_started) throw std::logic_error(where + "call start_wall_load first");
  if (!(t_end > t_start))
    throw std::invalid_argument(where + "t_end " + format_double(t_end) + " is not after t_start " +
                                format_double(t_start));
  d.append_row(d.wall_load, {t_start, t_end, fx, fy, y_fx, x_fy});
}

void ResultsWriter::start_base_motion() {
  Impl& d = *impl_;
  d.require_open("start_base_motion");
  if (d.base_motion_started)
    throw std::logic_error("results file '" + d.h5_path + "': start_base_motion: called twice");
  d.create_group("/base_motion");
  d.base_motion = d.create_series("/base_motion", kBaseMotionColumns);
  d.base_motion_started = true;
}

void ResultsWriter::append_base_motion(double t, double slide, double rotation, double uplift) {
  Impl& d = *impl_;
  d.require_open("append_base_motion");
  if (!d.base_motion_started)
    throw std::logic_error("results file '" + d.h5_path +
                           "': append_base_motion: call start_base_motion first");
  d.append_row(d.base_motion, {t, slide, rotation, uplift});
}

}  // namespace iw

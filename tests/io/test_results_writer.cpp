// Unit tests of ResultsWriter: small T3 and T6 meshes built by hand are written with meta,
// snapshots, probes, a section, energy and modes, then read back with the HDF5 C API and
// compared exactly (values are copied, never computed, so equality is the right test). Also:
// appends beyond one buffer, the file staying readable while the writer is open or after the
// process is killed, the XDMF companion, and the error paths.
#include "core/io/results_writer.h"

#include "core/error.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace iw {
namespace {

// The disc arrays of write_discs_initial, spelt out in the tests.
using Radii = std::vector<double>;
using Materials = std::vector<int>;

namespace fs = std::filesystem;

// ---- fixtures -------------------------------------------------------------------------------

// 2 x 2 unit squares on [0, 1]^2, each split along its lower-left to upper-right diagonal:
// 9 nodes and 8 T3, or 25 nodes and 8 T6 (the test-mesh factory's grid), with only the sets
// these tests check: node sets bottom, left and an empty one, edge set bottom.
FeMesh two_by_two(int order) {
  FeMesh mesh = test::structured_rectangle(1.0, 1.0, 2, 2, order);
  const Eigen::MatrixXi bottom = mesh.edge_sets.at("bottom");
  const std::vector<int> bottom_nodes = mesh.node_sets.at("bottom");
  const std::vector<int> left_nodes = mesh.node_sets.at("left");
  mesh.node_sets = {{"bottom", bottom_nodes}, {"left", left_nodes}, {"empty", {}}};
  mesh.edge_sets = {{"bottom", bottom}};
  return mesh;
}

ResultsMeta test_meta() {
  ResultsMeta meta;
  meta.program_version = "9.8.7-test";
  // Multi-line, quotes, non-ASCII: must come back byte for byte.
  meta.scene_text = "# scène \"test\"\n[wall]\nheight = 2.5  # m\n\n\ttab = 'x'\n";
  meta.scene_sha256 = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
  meta.scene_path = "scenes/wall.toml";
  meta.plane = "stress";
  meta.thickness = 0.35;
  return meta;
}

// Deterministic snapshot fields: every entry distinct so a transposition would show.
struct Snapshot {
  double time;
  Eigen::MatrixX2d displacement, velocity;
  Eigen::MatrixX3d stress, stress_nodal;
  Eigen::VectorXd von_mises;
};

Snapshot make_snapshot(const FeMesh& mesh, int k) {
  const int n = mesh.n_nodes();
  const int m = mesh.n_elements();
  Snapshot s;
  s.time = 0.125 * k + 1e-3;
  s.displacement.resize(n, 2);
  s.velocity.resize(n, 2);
  s.stress_nodal.resize(n, 3);
  s.von_mises.resize(n);
  s.stress.resize(m, 3);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 2; ++c) {
      s.displacement(i, c) = 1e-3 * (100 * k + 10 * i + c + 1);
      s.velocity(i, c) = -0.5 * (100 * k + 10 * i + c + 1);
    }
    for (int c = 0; c < 3; ++c) s.stress_nodal(i, c) = 1e5 * k + 1e3 * i + c;
    s.von_mises(i) = 2e5 * k + 7.0 * i;
  }
  for (int e = 0; e < m; ++e) {
    for (int c = 0; c < 3; ++c) s.stress(e, c) = -1e6 * k + 1e2 * e + c;
  }
  return s;
}

void write(ResultsWriter& writer, const Snapshot& s) {
  writer.write_snapshot(s.time, s.displacement, s.velocity, s.stress, s.stress_nodal,
                        s.von_mises);
}

fs::path output_dir() {
  const fs::path dir = fs::path(IW_BINARY_DIR) / "tests" / "io" / "unit_output";
  fs::create_directories(dir);
  return dir;
}

// The discs XDMF beside `h5`.
std::string discs_xdmf_of(const std::string& h5) {
  const fs::path path(h5);
  return (path.parent_path() / (path.stem().string() + "_discs.xdmf")).string();
}

// Each test writes its own file, so tests may run in parallel.
std::string output_file(const std::string& stem) {
  const fs::path path = output_dir() / (stem + ".h5");
  fs::remove(path);
  fs::remove(fs::path(path).replace_extension(".xdmf"));
  fs::remove(discs_xdmf_of(path.string()));
  return path.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

// ---- a minimal reader on the HDF5 C API ----------------------------------------------------

void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("HDF5 read failed: " + what);
}

class File {
 public:
  explicit File(const std::string& path) : id_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {
    require(id_ >= 0, "open " + path);
  }
  ~File() { H5Fclose(id_); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  hid_t id() const { return id_; }

  bool exists(const std::string& path) const {
    // H5Lexists needs every parent to exist, so walk the path one link at a time.
    std::string prefix;
    std::istringstream parts(path.substr(1));
    for (std::string part; std::getline(parts, part, '/');) {
      prefix += "/" + part;
      if (H5Lexists(id_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return true;
  }

  std::vector<hsize_t> dims(const std::string& path) const {
    const hid_t ds = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    require(ds >= 0, "open dataset " + path);
    const hid_t space = H5Dget_space(ds);
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> d(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space, d.data(), nullptr);
    H5Sclose(space);
    H5Dclose(ds);
    return d;
  }

  template <class T>
  std::vector<T> read(const std::string& path) const {
    static_assert(std::is_same_v<T, double> || std::is_same_v<T, int>);
    const hid_t ds = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    require(ds >= 0, "open dataset " + path);
    // The stored type must be what the format documents, not merely convertible to it.
    const hid_t type = H5Dget_type(ds);
    const bool is_double = H5Tequal(type, H5T_IEEE_F64LE) > 0;
    const bool is_int32 = H5Tequal(type, H5T_STD_I32LE) > 0;
    H5Tclose(type);
    require(std::is_same_v<T, double> ? is_double : is_int32, "type of " + path);
    std::size_t count = 1;
    for (const hsize_t d : dims(path)) count *= d;
    std::vector<T> values(count);
    if (count > 0) {
      const hid_t memory = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT;
      require(H5Dread(ds, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0,
              "read " + path);
    }
    H5Dclose(ds);
    return values;
  }

  template <class T>
  T attribute(const std::string& object, const std::string& name) const {
    const hid_t attr = H5Aopen_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT,
                                       H5P_DEFAULT);
    require(attr >= 0, "open attribute " + object + " " + name);
    T value{};
    if constexpr (std::is_same_v<T, std::string>) {
      value = read_string(attr, true, object + " " + name);
    } else {
      const hid_t memory = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT;
      require(H5Aread(attr, memory, &value) >= 0, "read attribute " + object + " " + name);
    }
    H5Aclose(attr);
    return value;
  }

  std::string string_dataset(const std::string& path) const {
    const hid_t ds = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    require(ds >= 0, "open dataset " + path);
    std::string value = read_string(ds, false, path);
    H5Dclose(ds);
    return value;
  }

  // 1D dataset of variable-length UTF-8 strings.
  std::vector<std::string> string_list(const std::string& path) const {
    const hid_t ds = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    require(ds >= 0, "open dataset " + path);
    const hid_t stored = H5Dget_type(ds);
    require(H5Tis_variable_str(stored) > 0, "variable-length string " + path);
    require(H5Tget_cset(stored) == H5T_CSET_UTF8, "UTF-8 string " + path);
    std::size_t count = 1;
    for (const hsize_t d : dims(path)) count *= d;
    std::vector<char*> texts(count, nullptr);
    std::vector<std::string> values;
    if (count > 0) {
      require(H5Dread(ds, stored, H5S_ALL, H5S_ALL, H5P_DEFAULT, texts.data()) >= 0,
              "read " + path);
      for (char* text : texts) {
        values.emplace_back(text != nullptr ? text : "");
        H5free_memory(text);
      }
    }
    H5Tclose(stored);
    H5Dclose(ds);
    return values;
  }

  // Filters of a chunked dataset (empty when contiguous).
  bool chunked(const std::string& path, bool* deflated) const {
    const hid_t ds = H5Dopen2(id_, path.c_str(), H5P_DEFAULT);
    require(ds >= 0, "open dataset " + path);
    const hid_t plist = H5Dget_create_plist(ds);
    const bool is_chunked = H5Pget_layout(plist) == H5D_CHUNKED;
    *deflated = false;
    for (int f = 0; f < H5Pget_nfilters(plist); ++f) {
      unsigned flags = 0;
      std::size_t n_values = 0;
      if (H5Pget_filter2(plist, static_cast<unsigned>(f), &flags, &n_values, nullptr, 0,
                         nullptr, nullptr) == H5Z_FILTER_DEFLATE) {
        *deflated = true;
      }
    }
    H5Pclose(plist);
    H5Dclose(ds);
    return is_chunked;
  }

 private:
  // Variable-length UTF-8 string, as the format documents.
  static std::string read_string(hid_t object, bool is_attribute, const std::string& what) {
    const hid_t stored = is_attribute ? H5Aget_type(object) : H5Dget_type(object);
    require(H5Tis_variable_str(stored) > 0, "variable-length string " + what);
    require(H5Tget_cset(stored) == H5T_CSET_UTF8, "UTF-8 string " + what);
    char* text = nullptr;
    const herr_t status = is_attribute
                              ? H5Aread(object, stored, &text)
                              : H5Dread(object, stored, H5S_ALL, H5S_ALL, H5P_DEFAULT, &text);
    H5Tclose(stored);
    require(status >= 0 && text != nullptr, "read string " + what);
    std::string value(text);
    H5free_memory(text);
    return value;
  }

  hid_t id_;
};

template <class Derived>
std::vector<typename Derived::Scalar> row_major(const Eigen::MatrixBase<Derived>& m) {
  std::vector<typename Derived::Scalar> values;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) values.push_back(m(r, c));
  }
  return values;
}

using Dims = std::vector<hsize_t>;

// Probe sample s of probe p, every column distinct.
double probe_value(int p, int s, int column) { return 1000.0 * p + 1e-3 * s + 0.1 * column; }

// ---- tests ----------------------------------------------------------------------------------

TEST(results_writer, WritesDocumentedLayoutT3) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("layout_t3");
  const int n_a = 10000;  // more than two buffers, not a multiple of the buffer size
  const int n_b = 4097;
  std::vector<Snapshot> snapshots;
  Eigen::MatrixX2d shape0 = Eigen::MatrixX2d::Zero(9, 2), shape1(9, 2);
  for (int i = 0; i < 9; ++i) shape1.row(i) << 0.01 * i, -0.02 * i;
  shape0(4, 1) = 1.0;
  {
    ResultsWriter writer(path, test_meta(), mesh);
    EXPECT_EQ(writer.h5_path(), path);
    EXPECT_EQ(writer.xdmf_path(), fs::path(path).replace_extension(".xdmf").string());
    writer.write_modes({3.5, 17.25}, {shape0, shape1});
    writer.add_probe("a", 0.25, 0.75, -1);
    writer.add_probe("b", 1.0, 0.0, 2);
    writer.add_section("base");
    int k = 0;
    for (int s = 0; s < n_a; ++s) {
      writer.append_probe("a", 1e-4 * s, probe_value(0, s, 1), probe_value(0, s, 2),
                          probe_value(0, s, 3), probe_value(0, s, 4));
      if (s < n_b) {
        writer.append_probe("b", 1e-4 * s, probe_value(1, s, 1), probe_value(1, s, 2),
                            probe_value(1, s, 3), probe_value(1, s, 4));
      }
      if (s < 300) writer.append_section("base", 1e-4 * s, -1.0 * s, 2.0 * s, 3.0 * s);
      if (s < 5) writer.append_energy(0.1 * s, 1.0 * s, 2.0 * s, 3.0 * s, 4.0 * s);
      // Snapshots in between appends, so that blocks of odd sizes reach the file.
      if (s == 0 || s == 4500 || s == 9999) {
        snapshots.push_back(make_snapshot(mesh, k++));
        write(writer, snapshots.back());
      }
    }
    writer.close();
  }

  File f(path);
  // /meta
  EXPECT_EQ(f.attribute<std::string>("/meta", "program_version"), "9.8.7-test");
  EXPECT_EQ(f.attribute<std::string>("/meta", "scene_sha256"), test_meta().scene_sha256);
  EXPECT_EQ(f.attribute<std::string>("/meta", "scene_path"), "scenes/wall.toml");
  EXPECT_EQ(f.attribute<std::string>("/meta", "units"), "SI");
  EXPECT_EQ(f.attribute<std::string>("/meta", "plane"), "stress");
  EXPECT_EQ(f.attribute<double>("/meta", "thickness"), 0.35);
  const std::string created = f.attribute<std::string>("/meta", "created");
  ASSERT_EQ(created.size(), 20u) << created;  // 2024-01-31T12:34:56Z
  EXPECT_EQ(created[4], '-');
  EXPECT_EQ(created[10], 'T');
  EXPECT_EQ(created.back(), 'Z');
  EXPECT_EQ(f.string_dataset("/meta/scene_text"), test_meta().scene_text);

  // /mesh
  EXPECT_EQ(f.dims("/mesh/nodes"), (Dims{9, 2}));
  EXPECT_EQ(f.read<double>("/mesh/nodes"), row_major(mesh.nodes));
  EXPECT_EQ(f.dims("/mesh/elements"), (Dims{8, 3}));
  EXPECT_EQ(f.read<int>("/mesh/elements"), row_major(mesh.elements));
  EXPECT_EQ(f.attribute<int>("/mesh/elements", "order"), 1);
  EXPECT_EQ(f.read<int>("/mesh/node_sets/bottom"), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(f.read<int>("/mesh/node_sets/left"), (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(f.dims("/mesh/node_sets/empty"), (Dims{0}));
  EXPECT_EQ(f.dims("/mesh/edge_sets/bottom"), (Dims{2, 2}));
  EXPECT_EQ(f.read<int>("/mesh/edge_sets/bottom"), (std::vector<int>{0, 1, 1, 2}));

  // /time and /snapshots
  ASSERT_EQ(f.dims("/time"), (Dims{3}));
  const std::vector<double> times = f.read<double>("/time");
  for (int k = 0; k < 3; ++k) {
    const Snapshot& s = snapshots[static_cast<std::size_t>(k)];
    const std::string g = "/snapshots/" + std::to_string(k);
    EXPECT_EQ(times[static_cast<std::size_t>(k)], s.time);
    EXPECT_EQ(f.attribute<double>(g, "time"), s.time);
    EXPECT_EQ(f.dims(g + "/displacement"), (Dims{9, 2}));
    EXPECT_EQ(f.read<double>(g + "/displacement"), row_major(s.displacement));
    EXPECT_EQ(f.dims(g + "/velocity"), (Dims{9, 2}));
    EXPECT_EQ(f.read<double>(g + "/velocity"), row_major(s.velocity));
    EXPECT_EQ(f.dims(g + "/stress"), (Dims{8, 3}));
    EXPECT_EQ(f.read<double>(g + "/stress"), row_major(s.stress));
    EXPECT_EQ(f.dims(g + "/stress_nodal"), (Dims{9, 3}));
    EXPECT_EQ(f.read<double>(g + "/stress_nodal"), row_major(s.stress_nodal));
    EXPECT_EQ(f.dims(g + "/von_mises_nodal"), (Dims{9}));
    EXPECT_EQ(f.read<double>(g + "/von_mises_nodal"), row_major(s.von_mises));
  }
  EXPECT_FALSE(f.exists("/snapshots/3"));

  // /probes
  const char* probe_columns[] = {"t", "sigma_xx", "sigma_yy", "sigma_xy", "von_mises"};
  for (int p = 0; p < 2; ++p) {
    const std::string g = std::string("/probes/") + (p == 0 ? "a" : "b");
    const int rows = p == 0 ? n_a : n_b;
    for (int c = 0; c < 5; ++c) {
      const std::string ds = g + "/" + probe_columns[c];
      ASSERT_EQ(f.dims(ds), (Dims{static_cast<hsize_t>(rows)})) << ds;
      const std::vector<double> values = f.read<double>(ds);
      for (int s = 0; s < rows; ++s) {
        const double expected = c == 0 ? 1e-4 * s : probe_value(p, s, c);
        ASSERT_EQ(values[static_cast<std::size_t>(s)], expected) << ds << " row " << s;
      }
      bool deflated = false;
      EXPECT_TRUE(f.chunked(ds, &deflated)) << ds;
      EXPECT_TRUE(deflated) << ds;
    }
  }
  EXPECT_EQ(f.attribute<double>("/probes/a", "x"), 0.25);
  EXPECT_EQ(f.attribute<double>("/probes/a", "y"), 0.75);
  EXPECT_EQ(f.attribute<int>("/probes/a", "node"), -1);
  EXPECT_EQ(f.attribute<double>("/probes/b", "x"), 1.0);
  EXPECT_EQ(f.attribute<int>("/probes/b", "node"), 2);

  // /sections
  const std::vector<double> section_t = f.read<double>("/sections/base/t");
  const std::vector<double> section_m = f.read<double>("/sections/base/M");
  ASSERT_EQ(section_t.size(), 300u);
  ASSERT_EQ(f.read<double>("/sections/base/N").size(), 300u);
  ASSERT_EQ(f.read<double>("/sections/base/V").size(), 300u);
  ASSERT_EQ(section_m.size(), 300u);
  EXPECT_EQ(section_t[299], 1e-4 * 299);
  EXPECT_EQ(f.read<double>("/sections/base/N")[7], -7.0);
  EXPECT_EQ(f.read<double>("/sections/base/V")[7], 14.0);
  EXPECT_EQ(section_m[7], 21.0);

  // /energy
  EXPECT_EQ(f.read<double>("/energy/t"), (std::vector<double>{0.0, 0.1, 0.2, 0.1 * 3, 0.4}));
  EXPECT_EQ(f.read<double>("/energy/kinetic"), (std::vector<double>{0, 1, 2, 3, 4}));
  EXPECT_EQ(f.read<double>("/energy/strain"), (std::vector<double>{0, 2, 4, 6, 8}));
  EXPECT_EQ(f.read<double>("/energy/external_work"), (std::vector<double>{0, 3, 6, 9, 12}));
  EXPECT_EQ(f.read<double>("/energy/damping_dissipated"),
            (std::vector<double>{0, 4, 8, 12, 16}));

  // /modes
  EXPECT_EQ(f.read<double>("/modes/frequencies_Hz"), (std::vector<double>{3.5, 17.25}));
  ASSERT_EQ(f.dims("/modes/shapes"), (Dims{2, 9, 2}));
  // [mode][node][component], row-major.
  std::vector<double> expected_shapes = row_major(shape0);
  for (const double v : row_major(shape1)) expected_shapes.push_back(v);
  EXPECT_EQ(f.read<double>("/modes/shapes"), expected_shapes);
}

TEST(results_writer, WritesT6ConnectivityAndEdgeSets) {
  const FeMesh mesh = two_by_two(2);
  const std::string path = output_file("layout_t6");
  const Snapshot s = make_snapshot(mesh, 1);
  {
    ResultsWriter writer(path, test_meta(), mesh);
    write(writer, s);
  }  // closed by the destructor
  File f(path);
  EXPECT_EQ(f.dims("/mesh/nodes"), (Dims{25, 2}));
  EXPECT_EQ(f.dims("/mesh/elements"), (Dims{8, 6}));
  EXPECT_EQ(f.read<int>("/mesh/elements"), row_major(mesh.elements));
  EXPECT_EQ(f.attribute<int>("/mesh/elements", "order"), 2);
  EXPECT_EQ(f.dims("/mesh/edge_sets/bottom"), (Dims{2, 3}));
  EXPECT_EQ(f.read<int>("/mesh/edge_sets/bottom"), (std::vector<int>{0, 2, 1, 2, 4, 3}));
  EXPECT_EQ(f.read<double>("/snapshots/0/displacement"), row_major(s.displacement));
  EXPECT_EQ(f.dims("/snapshots/0/stress"), (Dims{8, 3}));
  // No modes were written: the group is absent rather than empty.
  EXPECT_FALSE(f.exists("/modes"));

  const std::string xdmf = read_text(fs::path(path).replace_extension(".xdmf").string());
  EXPECT_NE(xdmf.find("TopologyType=\"Triangle_6\""), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find("NodesPerElement=\"6\""), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find("Dimensions=\"8 6\""), std::string::npos) << xdmf;
}

TEST(results_writer, AppendsReachTheFileInBlocks) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("blocks");
  ResultsWriter writer(path, test_meta(), mesh);
  writer.add_probe("p", 0, 0, -1);
  // A second handle on the same open file sees what has been handed to HDF5, which shows
  // whether rows are still buffered in the writer.
  const auto rows_in_file = [&] {
    File f(path);
    return f.dims("/probes/p/t").front();
  };
  for (int s = 0; s < 4095; ++s) writer.append_probe("p", s, 1, 2, 3, 4);
  EXPECT_EQ(rows_in_file(), 0u);  // still buffered: no per-sample HDF5 call
  writer.append_probe("p", 4095, 1, 2, 3, 4);
  EXPECT_EQ(rows_in_file(), 4096u);  // one full buffer written as one block
  for (int s = 4096; s < 5000; ++s) writer.append_probe("p", s, 1, 2, 3, 4);
  EXPECT_EQ(rows_in_file(), 4096u);
  writer.flush();
  EXPECT_EQ(rows_in_file(), 5000u);
  // A million samples stay cheap because they reach HDF5 in blocks.
  for (int s = 5000; s < 1'000'000; ++s) writer.append_probe("p", s, 1, 2, 3, 4);
  writer.close();
  File f(path);
  const std::vector<double> t = f.read<double>("/probes/p/t");
  ASSERT_EQ(t.size(), 1'000'000u);
  for (std::size_t s = 0; s < t.size(); ++s) ASSERT_EQ(t[s], static_cast<double>(s));
}

TEST(results_writer, FileIsReadableAfterASnapshotWhileTheWriterIsOpen) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("open_reader");
  const std::string copy = (output_dir() / "open_reader_copy.h5").string();
  ResultsWriter writer(path, test_meta(), mesh);
  writer.add_probe("p", 0, 0, -1);
  for (int s = 0; s < 10; ++s) writer.append_probe("p", s, s, s, s, s);
  const Snapshot s0 = make_snapshot(mesh, 0);
  write(writer, s0);
  writer.append_probe("p", 10, 0, 0, 0, 0);  // buffered, not part of the snapshot

  {
    // Another handle on the live file.
    File f(path);
    EXPECT_EQ(f.dims("/time"), (Dims{1}));
    EXPECT_EQ(f.read<double>("/snapshots/0/velocity"), row_major(s0.velocity));
    EXPECT_EQ(f.dims("/probes/p/t"), (Dims{10}));
  }
  {
    // The bytes on disk right now, as a crash would leave them.
    fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
    File f(copy);
    EXPECT_EQ(f.read<double>("/time"), (std::vector<double>{s0.time}));
    EXPECT_EQ(f.read<double>("/snapshots/0/displacement"), row_major(s0.displacement));
    EXPECT_EQ(f.read<double>("/probes/p/sigma_xx").size(), 10u);
    EXPECT_EQ(f.string_dataset("/meta/scene_text"), test_meta().scene_text);
  }
  write(writer, make_snapshot(mesh, 1));
  writer.close();
  File f(path);
  EXPECT_EQ(f.dims("/time"), (Dims{2}));
  EXPECT_EQ(f.dims("/probes/p/t"), (Dims{11}));
}

TEST(results_writer_death, KilledRunKeepsEveryCompletedSnapshot) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("killed");
  // The child writes two snapshots, appends more probe rows and is killed before close().
  EXPECT_EXIT(
      {
        ResultsWriter writer(path, test_meta(), mesh);
        writer.add_probe("p", 0, 0, -1);
        for (int k = 0; k < 2; ++k) {
          for (int s = 0; s < 100; ++s) writer.append_probe("p", 100 * k + s, 1, 2, 3, 4);
          write(writer, make_snapshot(mesh, k));
        }
        for (int s = 0; s < 50; ++s) writer.append_probe("p", 1000 + s, 1, 2, 3, 4);
        std::raise(SIGKILL);
      },
      testing::KilledBySignal(SIGKILL), "");
  File f(path);
  EXPECT_EQ(f.dims("/time"), (Dims{2}));
  EXPECT_EQ(f.read<double>("/snapshots/1/stress"), row_major(make_snapshot(mesh, 1).stress));
  EXPECT_EQ(f.dims("/probes/p/t"), (Dims{200}));
  const std::string xdmf = read_text(fs::path(path).replace_extension(".xdmf").string());
  EXPECT_EQ(count_of(xdmf, "<Time Value="), 2) << xdmf;
}

TEST(results_writer, XdmfHasTheMeshAloneThenOneGridPerSnapshot) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("xdmf");
  const std::string xdmf_path = fs::path(path).replace_extension(".xdmf").string();
  ResultsWriter writer(path, test_meta(), mesh);

  std::string xdmf = read_text(xdmf_path);
  EXPECT_NE(xdmf.find("<Xdmf Version=\"3.0\">"), std::string::npos) << xdmf;
  EXPECT_EQ(xdmf.find("Collection"), std::string::npos) << xdmf;
  EXPECT_EQ(count_of(xdmf, "<Grid "), 1) << xdmf;
  EXPECT_NE(xdmf.find("TopologyType=\"Triangle\""), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find(">xdmf.h5:/mesh/elements<"), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find(">xdmf.h5:/mesh/nodes<"), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find("GeometryType=\"XY\""), std::string::npos) << xdmf;

  for (int k = 0; k < 3; ++k) {
    write(writer, make_snapshot(mesh, k));
    xdmf = read_text(xdmf_path);
    EXPECT_EQ(count_of(xdmf, "<Time Value="), k + 1);
  }
  EXPECT_NE(xdmf.find("CollectionType=\"Temporal\""), std::string::npos) << xdmf;
  EXPECT_EQ(count_of(xdmf, "<Grid "), 4) << xdmf;
  // Times are written so that they read back exactly.
  EXPECT_NE(xdmf.find("<Time Value=\"0.251\"/>"), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find(">xdmf.h5:/snapshots/2/displacement<"), std::string::npos);
  EXPECT_NE(xdmf.find(">xdmf.h5:/snapshots/2/von_mises_nodal<"), std::string::npos);
  EXPECT_NE(xdmf.find(">xdmf.h5:/snapshots/2/stress_nodal<"), std::string::npos);
  EXPECT_NE(xdmf.find("Name=\"stress\" AttributeType=\"Vector\" Center=\"Cell\""),
            std::string::npos);
  EXPECT_FALSE(fs::exists(xdmf_path + ".tmp"));
  writer.close();
}

TEST(results_writer, MissingFolderIsAnInputErrorNamingThePath) {
  const std::string path = (output_dir() / "no_such_folder" / "results.h5").string();
  try {
    ResultsWriter writer(path, test_meta(), two_by_two(1));
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(results_writer, HdfFailureThrowsNamingFileAndDatasetWithoutPrinting) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("hdf_failure");
  ResultsWriter writer(path, test_meta(), mesh);
  writer.write_modes({1.0}, {Eigen::MatrixX2d::Zero(9, 2)});
  testing::internal::CaptureStderr();
  try {
    writer.write_modes({1.0}, {Eigen::MatrixX2d::Zero(9, 2)});  // /modes exists already
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("/modes"), std::string::npos) << message;
  }
  // HDF5's automatic error printing is off: the exception is the only report.
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  // The writer still works after a failed call.
  write(writer, make_snapshot(mesh, 0));
  writer.close();
}

TEST(results_writer, RejectsMisuse) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("misuse");
  ResultsWriter writer(path, test_meta(), mesh);
  EXPECT_THROW(writer.append_probe("nope", 0, 0, 0, 0, 0), std::invalid_argument);
  EXPECT_THROW(writer.append_section("nope", 0, 0, 0, 0), std::invalid_argument);
  writer.add_probe("p", 0, 0, -1);
  EXPECT_THROW(writer.add_probe("p", 0, 0, -1), std::invalid_argument);
  EXPECT_THROW(writer.add_probe("a/b", 0, 0, -1), InputError);
  EXPECT_THROW(writer.add_section(""), InputError);
  Snapshot s = make_snapshot(mesh, 0);
  s.stress.conservativeResize(7, 3);
  EXPECT_THROW(write(writer, s), std::invalid_argument);
  EXPECT_THROW(writer.write_modes({1.0, 2.0}, {Eigen::MatrixX2d::Zero(9, 2)}),
               std::invalid_argument);
  EXPECT_THROW(writer.write_modes({1.0}, {Eigen::MatrixX2d::Zero(8, 2)}), std::invalid_argument);
  writer.close();
  writer.close();  // closing twice is harmless
  EXPECT_THROW(writer.append_energy(0, 0, 0, 0, 0), std::logic_error);
  EXPECT_THROW(write(writer, make_snapshot(mesh, 0)), std::logic_error);

  FeMesh bad = mesh;
  bad.node_sets["x/y"] = {0};
  EXPECT_THROW(ResultsWriter(output_file("misuse_set"), test_meta(), bad), InputError);
  EXPECT_THROW(ResultsWriter((output_dir() / "misuse.xdmf").string(), test_meta(), mesh),
               InputError);
}

// ---- discs (DEM) ----------------------------------------------------------------------------

// A scene without FE body: no nodes, no elements.
FeMesh no_mesh() { return FeMesh{}; }

// Disc state of one snapshot: the discs in `ids`, every value distinct and derived from the id
// and the snapshot number so that a misplaced row or column shows.
struct DiscSnapshot {
  double time;
  std::vector<int> ids;
  std::vector<double> x, y, vx, vy, theta, omega, radius;
};

DiscSnapshot make_disc_snapshot(int k, const std::vector<int>& ids) {
  DiscSnapshot s;
  s.time = 0.02 * k + 0.5;
  s.ids = ids;
  for (const int id : ids) {
    s.x.push_back(1.0 * id + 0.01 * k);
    s.y.push_back(-2.0 * id - 0.01 * k);
    s.vx.push_back(10.0 * id + k + 0.25);
    s.vy.push_back(-10.0 * id - k - 0.5);
    s.theta.push_back(0.1 * id * k);
    s.omega.push_back(3.0 * id - k);
    s.radius.push_back(0.05 * (id + 1));
  }
  return s;
}

void write(ResultsWriter& writer, const DiscSnapshot& s) {
  writer.write_disc_snapshot(s.time, s.ids, s.x, s.y, s.vx, s.vy, s.theta, s.omega, s.radius);
}

std::vector<double> interleave(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) {
    out.push_back(a[i]);
    out.push_back(b[i]);
  }
  return out;
}

void write_initial_discs(ResultsWriter& writer) {
  // ids deliberately not 0..n-1 and not sorted.
  writer.write_discs_initial({7, 3, 11, 5}, Radii{0.4, 0.2, 0.6, 0.3},
                             Materials{1, 0, 1, 0}, {"granite", "limestone"}, 0.8);
}

void expect_disc_snapshot(const File& f, int k, const DiscSnapshot& s) {
  const std::string g = "/disc_snapshots/" + std::to_string(k);
  const auto m = static_cast<hsize_t>(s.ids.size());
  EXPECT_EQ(f.attribute<double>(g, "time"), s.time) << g;
  EXPECT_EQ(f.dims(g + "/id"), (Dims{m})) << g;
  EXPECT_EQ(f.read<int>(g + "/id"), s.ids) << g;
  EXPECT_EQ(f.dims(g + "/position"), (Dims{m, 2})) << g;
  EXPECT_EQ(f.read<double>(g + "/position"), interleave(s.x, s.y)) << g;
  EXPECT_EQ(f.dims(g + "/velocity"), (Dims{m, 2})) << g;
  EXPECT_EQ(f.read<double>(g + "/velocity"), interleave(s.vx, s.vy)) << g;
  EXPECT_EQ(f.read<double>(g + "/theta"), s.theta) << g;
  EXPECT_EQ(f.read<double>(g + "/omega"), s.omega) << g;
  EXPECT_EQ(f.read<double>(g + "/radius"), s.radius) << g;
  EXPECT_EQ(f.dims(g + "/theta"), (Dims{m})) << g;
  std::vector<int> vertex(s.ids.size());
  for (std::size_t i = 0; i < vertex.size(); ++i) vertex[i] = static_cast<int>(i);
  EXPECT_EQ(f.read<int>(g + "/vertex"), vertex) << g;
}

TEST(results_writer_discs, DemOnlyFileHasEmptyMeshDiscsSnapshotsAndEnergy) {
  const std::string path = output_file("dem_only");
  const std::vector<DiscSnapshot> snapshots{make_disc_snapshot(0, {7, 3, 11, 5}),
                                            make_disc_snapshot(1, {3, 11, 5}),
                                            make_disc_snapshot(2, {11})};
  const int n_energy = 5000;  // more than one buffer
  {
    ResultsWriter writer(path, test_meta(), no_mesh());
    EXPECT_EQ(writer.xdmf_path(), "");
    EXPECT_EQ(writer.discs_xdmf_path(), discs_xdmf_of(path));
    write_initial_discs(writer);
    EXPECT_FALSE(fs::exists(discs_xdmf_of(path)));  // no disc snapshot yet
    for (int s = 0; s < n_energy; ++s) {
      writer.append_dem_energy(1e-4 * s, {{"kinetic", 1.0 * s},
                                          {"gravity_work", -2.0 * s},
                                          {"contact_dissipated", 0.5 * s}});
      // Disc snapshots in between appends, so that blocks of odd sizes reach the file.
      if (s == 10) write(writer, snapshots[0]);
      if (s == 2000) write(writer, snapshots[1]);
      if (s == n_energy - 1) write(writer, snapshots[2]);
    }
    writer.close();
  }
  EXPECT_FALSE(fs::exists(fs::path(path).replace_extension(".xdmf")));

  File f(path);
  EXPECT_EQ(f.attribute<std::string>("/meta", "units"), "SI");
  // /mesh is there, with 0-row datasets.
  EXPECT_EQ(f.dims("/mesh/nodes"), (Dims{0, 2}));
  EXPECT_EQ(f.dims("/mesh/elements"), (Dims{0, 3}));
  EXPECT_EQ(f.attribute<int>("/mesh/elements", "order"), 1);
  EXPECT_TRUE(f.exists("/mesh/node_sets"));
  EXPECT_TRUE(f.exists("/mesh/edge_sets"));
  EXPECT_EQ(f.dims("/time"), (Dims{0}));
  EXPECT_TRUE(f.exists("/snapshots"));
  EXPECT_FALSE(f.exists("/snapshots/0"));
  EXPECT_FALSE(f.exists("/modes"));

  // /discs
  EXPECT_EQ(f.read<int>("/discs/initial/id"), (std::vector<int>{7, 3, 11, 5}));
  EXPECT_EQ(f.read<double>("/discs/initial/radius"), (std::vector<double>{0.4, 0.2, 0.6, 0.3}));
  EXPECT_EQ(f.read<int>("/discs/initial/material"), (std::vector<int>{1, 0, 1, 0}));
  EXPECT_EQ(f.attribute<double>("/discs/initial", "thickness"), 0.8);
  EXPECT_EQ(f.dims("/discs/materials"), (Dims{2}));
  EXPECT_EQ(f.string_list("/discs/materials"), (std::vector<std::string>{"granite", "limestone"}));

  // /disc_time and /disc_snapshots, shrinking
  EXPECT_EQ(f.read<double>("/disc_time"),
            (std::vector<double>{snapshots[0].time, snapshots[1].time, snapshots[2].time}));
  bool deflated = false;
  EXPECT_TRUE(f.chunked("/disc_time", &deflated));
  for (int k = 0; k < 3; ++k) expect_disc_snapshot(f, k, snapshots[static_cast<std::size_t>(k)]);
  EXPECT_FALSE(f.exists("/disc_snapshots/3"));

  // /dem_energy
  const char* names[] = {"t", "kinetic", "gravity_work", "contact_dissipated"};
  const double factor[] = {1e-4, 1.0, -2.0, 0.5};
  for (int c = 0; c < 4; ++c) {
    const std::string ds = std::string("/dem_energy/") + names[c];
    const std::vector<double> values = f.read<double>(ds);
    ASSERT_EQ(values.size(), static_cast<std::size_t>(n_energy)) << ds;
    for (int s = 0; s < n_energy; ++s) {
      ASSERT_EQ(values[static_cast<std::size_t>(s)], factor[c] * s) << ds << " row " << s;
    }
    EXPECT_TRUE(f.chunked(ds, &deflated)) << ds;
  }
  // /energy (FE) is still there, empty.
  EXPECT_EQ(f.dims("/energy/kinetic"), (Dims{0}));

  // The discs XDMF: a temporal collection of 3 point clouds.
  const std::string xdmf = read_text(discs_xdmf_of(path));
  EXPECT_NE(xdmf.find("CollectionType=\"Temporal\""), std::string::npos) << xdmf;
  EXPECT_EQ(count_of(xdmf, "<Time Value="), 3) << xdmf;
  EXPECT_EQ(count_of(xdmf, "TopologyType=\"Polyvertex\""), 3) << xdmf;
  EXPECT_NE(xdmf.find("NumberOfElements=\"4\" NodesPerElement=\"1\""), std::string::npos);
  EXPECT_NE(xdmf.find("NumberOfElements=\"3\" NodesPerElement=\"1\""), std::string::npos);
  EXPECT_NE(xdmf.find("NumberOfElements=\"1\" NodesPerElement=\"1\""), std::string::npos);
  EXPECT_NE(xdmf.find(">dem_only.h5:/disc_snapshots/2/vertex<"), std::string::npos) << xdmf;
  EXPECT_NE(xdmf.find(">dem_only.h5:/disc_snapshots/2/position<"), std::string::npos);
  EXPECT_NE(xdmf.find("Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\""),
            std::string::npos);
  EXPECT_NE(xdmf.find("Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\""),
            std::string::npos);
  EXPECT_NE(xdmf.find("Name=\"omega\" AttributeType=\"Scalar\""), std::string::npos);
  EXPECT_NE(xdmf.find("Name=\"id\" AttributeType=\"Scalar\""), std::string::npos);
  EXPECT_FALSE(fs::exists(discs_xdmf_of(path) + ".tmp"));
}

TEST(results_writer_discs, DiscsXdmfIsRewrittenAfterEachDiscSnapshot) {
  const std::string path = output_file("discs_xdmf");
  // A stale discs XDMF from an earlier run must not survive a new file.
  { std::ofstream(discs_xdmf_of(path)) << "stale"; }
  ResultsWriter writer(path, test_meta(), no_mesh());
  EXPECT_FALSE(fs::exists(discs_xdmf_of(path)));
  write_initial_discs(writer);
  for (int k = 0; k < 3; ++k) {
    write(writer, make_disc_snapshot(k, {3, 5}));
    EXPECT_EQ(count_of(read_text(discs_xdmf_of(path)), "<Time Value="), k + 1);
    // Flushed: another handle on the live file sees the snapshot.
    File f(path);
    EXPECT_EQ(f.dims("/disc_time"), (Dims{static_cast<hsize_t>(k + 1)}));
    EXPECT_EQ(f.read<int>("/disc_snapshots/" + std::to_string(k) + "/id"),
              (std::vector<int>{3, 5}));
  }
  // Every disc has left: an empty step is still a valid step.
  write(writer, make_disc_snapshot(3, {}));
  writer.close();
  File f(path);
  EXPECT_EQ(f.dims("/disc_snapshots/3/position"), (Dims{0, 2}));
  EXPECT_EQ(f.dims("/disc_snapshots/3/id"), (Dims{0}));
  EXPECT_EQ(count_of(read_text(discs_xdmf_of(path)), "NumberOfElements=\"0\""), 1);
}

TEST(results_writer_discs, CoupledFileHasMeshSnapshotsAndDiscSnapshots) {
  const FeMesh mesh = two_by_two(1);
  const std::string path = output_file("coupled");
  const std::string xdmf_path = fs::path(path).replace_extension(".xdmf").string();
  {
    ResultsWriter writer(path, test_meta(), mesh);
    EXPECT_EQ(writer.xdmf_path(), xdmf_path);
    write_initial_discs(writer);
    write(writer, make_snapshot(mesh, 0));
    write(writer, make_disc_snapshot(0, {7, 3, 11, 5}));
    write(writer, make_disc_snapshot(1, {7, 5}));
    write(writer, make_snapshot(mesh, 1));
    writer.append_dem_energy(0.0, {{"kinetic", 4.0}});
    writer.append_energy(0.0, 1, 2, 3, 4);
  }
  File f(path);
  EXPECT_EQ(f.read<double>("/mesh/nodes"), row_major(mesh.nodes));
  EXPECT_EQ(f.dims("/time"), (Dims{2}));
  EXPECT_EQ(f.dims("/disc_time"), (Dims{2}));
  EXPECT_EQ(f.read<double>("/snapshots/1/velocity"), row_major(make_snapshot(mesh, 1).velocity));
  expect_disc_snapshot(f, 0, make_disc_snapshot(0, {7, 3, 11, 5}));
  expect_disc_snapshot(f, 1, make_disc_snapshot(1, {7, 5}));
  EXPECT_EQ(f.read<double>("/dem_energy/kinetic"), (std::vector<double>{4.0}));
  EXPECT_EQ(f.read<double>("/energy/kinetic"), (std::vector<double>{1.0}));
  // Two XDMF files, each with its own steps.
  const std::string fe = read_text(xdmf_path);
  EXPECT_EQ(count_of(fe, "<Time Value="), 2) << fe;
  EXPECT_EQ(fe.find("disc"), std::string::npos) << fe;
  const std::string discs = read_text(discs_xdmf_of(path));
  EXPECT_EQ(count_of(discs, "<Time Value="), 2) << discs;
  EXPECT_EQ(discs.find("/mesh/"), std::string::npos) << discs;
}

TEST(results_writer_discs, DemOnlyRejectsFeSnapshotsAndModes) {
  const std::string path = output_file("dem_only_misuse");
  ResultsWriter writer(path, test_meta(), no_mesh());
  EXPECT_THROW(writer.write_snapshot(0.0, Eigen::MatrixX2d(0, 2), Eigen::MatrixX2d(0, 2),
                                     Eigen::MatrixX3d(0, 3), Eigen::MatrixX3d(0, 3),
                                     Eigen::VectorXd(0)),
               std::logic_error);
  EXPECT_THROW(writer.write_modes({}, {}), std::logic_error);
  writer.close();
  File f(path);
  EXPECT_FALSE(f.exists("/snapshots/0"));
  EXPECT_FALSE(f.exists("/modes"));
  EXPECT_FALSE(f.exists("/discs"));  // no discs written: no disc groups
  EXPECT_FALSE(f.exists("/dem_energy"));
}

TEST(results_writer_discs, RejectsDiscMisuse) {
  const std::string path = output_file("discs_misuse");
  ResultsWriter writer(path, test_meta(), no_mesh());
  const DiscSnapshot s = make_disc_snapshot(0, {3, 5});
  EXPECT_THROW(write(writer, s), std::logic_error);  // before write_discs_initial

  const std::vector<std::string> materials{"granite"};
  EXPECT_THROW(writer.write_discs_initial({1, 2}, Radii{0.1}, Materials{0, 0}, materials, 1.0),
               std::invalid_argument);
  EXPECT_THROW(writer.write_discs_initial({1, 2}, Radii{0.1, 0.2}, Materials{0}, materials, 1.0),
               std::invalid_argument);
  EXPECT_THROW(writer.write_discs_initial({1, 2}, Radii{0.1, 0.2}, Materials{0, 1}, materials, 1.0),
               std::invalid_argument);  // material 1 not in the list
  EXPECT_THROW(writer.write_discs_initial({1, 1}, Radii{0.1, 0.2}, Materials{0, 0}, materials, 1.0),
               std::invalid_argument);  // repeated id
  EXPECT_THROW(writer.write_discs_initial({1, 2}, Radii{0.1, -0.2}, Materials{0, 0}, materials,
                                          1.0),
               std::invalid_argument);
  EXPECT_THROW(writer.write_discs_initial({1, 2}, Radii{0.1, 0.2}, Materials{0, 0}, materials, 0.0),
               std::invalid_argument);
  write_initial_discs(writer);  // the failed calls wrote nothing
  EXPECT_THROW(write_initial_discs(writer), std::logic_error);

  // Each per-disc vector one entry short, in turn.
  for (int field = 0; field < 7; ++field) {
    DiscSnapshot bad = s;
    std::vector<double>* vectors[] = {&bad.x,     &bad.y,     &bad.vx,    &bad.vy,
                                      &bad.theta, &bad.omega, &bad.radius};
    vectors[field]->pop_back();
    EXPECT_THROW(write(writer, bad), std::invalid_argument) << "field " << field;
  }
  DiscSnapshot unknown = s;
  unknown.ids[1] = 4;  // not an initial id
  EXPECT_THROW(write(writer, unknown), std::invalid_argument);
  DiscSnapshot twice = s;
  twice.ids[1] = 3;
  EXPECT_THROW(write(writer, twice), std::invalid_argument);
  DiscSnapshot bad_time = s;
  bad_time.time = std::nan("");
  EXPECT_THROW(write(writer, bad_time), std::invalid_argument);
  write(writer, s);  // still works, and is snapshot 0

  EXPECT_THROW(writer.append_dem_energy(0, {{"t", 1.0}}), std::invalid_argument);
  EXPECT_THROW(writer.append_dem_energy(0, {{"a", 1.0}, {"a", 2.0}}), std::invalid_argument);
  EXPECT_THROW(writer.append_dem_energy(0, {{"a/b", 1.0}}), std::invalid_argument);
  writer.append_dem_energy(0, {{"kinetic", 1.0}, {"work", 2.0}});
  EXPECT_THROW(writer.append_dem_energy(1, {{"work", 2.0}, {"kinetic", 1.0}}),
               std::invalid_argument);  // same names, other order
  EXPECT_THROW(writer.append_dem_energy(1, {{"kinetic", 1.0}}), std::invalid_argument);
  EXPECT_THROW(writer.append_dem_energy(1, {{"kinetic", 1.0}, {"work", 2.0}, {"x", 3.0}}),
               std::invalid_argument);
  EXPECT_THROW(writer.append_dem_energy(1, {{"kinetic", 1.0}, {"heat", 2.0}}),
               std::invalid_argument);
  writer.append_dem_energy(1, {{"kinetic", 3.0}, {"work", 4.0}});
  writer.close();
  EXPECT_THROW(write(writer, s), std::logic_error);
  EXPECT_THROW(writer.append_dem_energy(2, {{"kinetic", 3.0}, {"work", 4.0}}), std::logic_error);
  EXPECT_THROW(write_initial_discs(writer), std::logic_error);

  File f(path);
  EXPECT_EQ(f.read<int>("/discs/initial/id"), (std::vector<int>{7, 3, 11, 5}));
  EXPECT_EQ(f.dims("/disc_time"), (Dims{1}));
  EXPECT_FALSE(f.exists("/disc_snapshots/1"));
  EXPECT_EQ(f.read<double>("/dem_energy/t"), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(f.read<double>("/dem_energy/work"), (std::vector<double>{2.0, 4.0}));
}

TEST(results_writer_discs_death, KilledRunKeepsEveryCompletedDiscSnapshot) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const std::string path = output_file("discs_killed");
  EXPECT_EXIT(
      {
        ResultsWriter writer(path, test_meta(), no_mesh());
        write_initial_discs(writer);
        writer.append_dem_energy(0.0, {{"kinetic", 1.0}});
        write(writer, make_disc_snapshot(0, {7, 3}));
        write(writer, make_disc_snapshot(1, {7}));
        writer.append_dem_energy(1.0, {{"kinetic", 2.0}});
        std::raise(SIGKILL);
      },
      testing::KilledBySignal(SIGKILL), "");
  File f(path);
  EXPECT_EQ(f.dims("/disc_time"), (Dims{2}));
  expect_disc_snapshot(f, 1, make_disc_snapshot(1, {7}));
  EXPECT_EQ(f.read<double>("/dem_energy/kinetic"), (std::vector<double>{1.0}));
  EXPECT_EQ(count_of(read_text(discs_xdmf_of(path)), "<Time Value="), 2);
}

}  // namespace
}  // namespace iw

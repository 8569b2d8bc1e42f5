// /interface_loads (docs/results-format.md): InterfaceRecord's means over its intervals keep the
// impulse of the loads it was given; the writer stores the rows and read_results gives them
// back bit for bit, also across the writer's buffer flushes; a file reopened for a resumed run
// is cut back to the checkpoint's rows; misuse is refused.
#include "core/coupling/pinballs.h"
#include "core/results/results_reader.h"
#include "core/io/results_writer.h"
#include "core/sim/checkpoint.h"
#include "core/sim/interface_record.h"
#include "tests/fem/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace iw {
namespace {

namespace fs = std::filesystem;

std::string output_file(const std::string& stem) {
  const fs::path dir = fs::path(IW_BINARY_DIR) / "tests" / "io" / "unit_output";
  fs::create_directories(dir);
  const fs::path path = dir / (stem + ".h5");
  fs::remove(path);
  return path.string();
}

ResultsMeta meta() {
  ResultsMeta m;
  m.program_version = "impactwall test";
  m.scene_text = "title = \"interface\"\n";
  m.scene_sha256 = std::string(64, 'b');
  m.scene_path = "scene.toml";
  m.plane = "strain";
  return m;
}

// A load on nodes 1 and 4 of a 6-node mesh (12 DOFs), varying with the step.
Eigen::VectorXd load_of(long step) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(12);
  f(2) = 1000.0 * std::sin(0.1 * static_cast<double>(step));
  f(3) = -250.0 + static_cast<double>(step);
  f(8) = 1.0 / (1.0 + static_cast<double>(step));
  f(9) = step % 3 == 0 ? 0.0 : 7.5;
  return f;
}

TEST(InterfaceRecord, MeanOverEachIntervalKeepsTheImpulse) {
  const FeMesh mesh = test::structured_rectangle(2.0, 1.0, 2, 1, 1);   // 6 nodes
  ASSERT_EQ(mesh.n_nodes(), 6);
  const std::string path = output_file("interface_record");
  const double dt = 1e-3;
  const long steps = 10;   // every 4: rows of 4, 4 and 2 steps
  {
    ResultsWriter writer(path, meta(), mesh);
    InterfaceRecord record({1, 4}, 12, 4, dt);
    record.start(writer);
    for (long k = 1; k <= steps; ++k) record.add(k, load_of(k), &writer, k == steps);
  }
  const StoredResults r = read_results(path);
  ASSERT_TRUE(r.interface_loads.has_value());
  const StoredInterfaceLoads& il = *r.interface_loads;
  EXPECT_EQ(il.every, 4);
  EXPECT_EQ(il.dt, dt);
  EXPECT_EQ(il.nodes, (std::vector<int>{1, 4}));
  ASSERT_EQ(il.force.rows(), 3);
  ASSERT_EQ(il.force.cols(), 4);
  const std::vector<double> starts{0.0, 4 * dt, 8 * dt}, ends{4 * dt, 8 * dt, 10 * dt};
  for (int row = 0; row < 3; ++row) {
    EXPECT_DOUBLE_EQ(il.t_start[static_cast<std::size_t>(row)], starts[static_cast<std::size_t>(row)]);
    EXPECT_DOUBLE_EQ(il.t_end[static_cast<std::size_t>(row)], ends[static_cast<std::size_t>(row)]);
  }
  // Row means times their intervals: the impulse of every DOF, to round-off.
  const int dofs[4] = {2, 3, 8, 9};
  for (int c = 0; c < 4; ++c) {
    double impulse = 0.0, recorded = 0.0;
    for (long k = 1; k <= steps; ++k) impulse += load_of(k)(dofs[c]) * dt;
    for (int row = 0; row < 3; ++row)
      recorded += il.force(row, c) * (il.t_end[static_cast<std::size_t>(row)] -
                                      il.t_start[static_cast<std::size_t>(row)]);
    EXPECT_NEAR(recorded, impulse, 1e-12 * (1.0 + std::abs(impulse))) << "DOF " << dofs[c];
  }
  // The first row is the plain mean of steps 1-4.
  double mean = 0.0;
  for (long k = 1; k <= 4; ++k) mean += load_of(k)(3) / 4.0;
  EXPECT_DOUBLE_EQ(il.force(0, 1), mean);
}

TEST(InterfaceRecord, RefusesALoadOutsideItsNodes) {
  InterfaceRecord record({1, 4}, 12, 1, 1e-3);
  Eigen::VectorXd f = load_of(1);
  f(0) = 1.0;   // node 0, not recorded
  EXPECT_THROW(record.add(1, f, nullptr, false), std::logic_error);
  EXPECT_THROW(InterfaceRecord({4, 1}, 12, 1, 1e-3), std::invalid_argument);
  EXPECT_THROW(InterfaceRecord({1, 6}, 12, 1, 1e-3), std::invalid_argument);
  EXPECT_THROW(InterfaceRecord({1}, 12, 0, 1e-3), std::invalid_argument);
}

TEST(InterfaceRecord, NodesOfThePinballElements) {
  // 3 x 3 squares: the middle square's two triangles have no boundary edge, so no pinball.
  const FeMesh mesh = test::structured_rectangle(3.0, 3.0, 3, 3, 1);
  const PinballLayout layout(mesh, 2);
  std::set<int> expected;
  for (std::size_t k = 0; k < layout.size(); ++k)
    for (int n : layout.nodes(k)) expected.insert(n);
  const std::vector<int> nodes = InterfaceRecord::reachable_nodes(mesh, layout);
  EXPECT_EQ(nodes, std::vector<int>(expected.begin(), expected.end()));
  EXPECT_GT(layout.size(), 0u);
}

// A stopped run: the open interval goes into the checkpoint, the part-filled row is written at
// the stop; the reopened file drops that row and the restored record continues to the same
// rows as an uninterrupted one.
TEST(InterfaceRecord, ResumedRunEqualsUninterrupted) {
  const FeMesh mesh = test::structured_rectangle(2.0, 1.0, 2, 1, 1);
  const double dt = 2e-4;
  const long steps = 23, stop_at = 14;   // every 5: the stop falls inside a row
  const std::string whole = output_file("interface_whole"), part = output_file("interface_part");
  {
    ResultsWriter writer(whole, meta(), mesh);
    InterfaceRecord record({1, 4}, 12, 5, dt);
    record.start(writer);
    for (long k = 1; k <= steps; ++k) record.add(k, load_of(k), &writer, k == steps);
  }
  std::string state;
  ResultsPosition at;
  {
    ResultsWriter writer(part, meta(), mesh);
    InterfaceRecord record({1, 4}, 12, 5, dt);
    record.start(writer);
    for (long k = 1; k < stop_at; ++k) record.add(k, load_of(k), &writer, false);
    at = writer.position();
    CheckpointWriter out;
    record.save(out);
    state = out.take();
    record.close(&writer);   // the stopped run's last, part-filled row
  }
  EXPECT_EQ(read_results(part).interface_loads->force.rows(), 3);
  {
    ResultsWriter writer(part, at, meta().scene_sha256);
    InterfaceRecord record({1, 4}, 12, 5, dt);
    CheckpointReader in(state, "checkpoint");
    record.restore(in);
    for (long k = stop_at; k <= steps; ++k) record.add(k, load_of(k), &writer, k == steps);
  }
  const StoredInterfaceLoads a = *read_results(whole).interface_loads;
  const StoredInterfaceLoads b = *read_results(part).interface_loads;
  EXPECT_EQ(a.t_start, b.t_start);
  EXPECT_EQ(a.t_end, b.t_end);
  ASSERT_EQ(a.force.rows(), 5);
  EXPECT_TRUE(a.force == b.force);
}

TEST(ResultsWriterInterfaceLoads, ManyRowsRoundTripAcrossFlushes) {
  const FeMesh mesh = test::structured_rectangle(4.0, 2.0, 4, 2, 1);   // 15 nodes
  const std::string path = output_file("interface_many");
  const std::vector<int> nodes{0, 3, 7, 14};
  const int rows = 10000;   // more than the writer buffers between flushes
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  Eigen::MatrixXd expected(rows, 8);
  {
    ResultsWriter writer(path, meta(), mesh);
    writer.start_interface_loads(nodes, 1, 1e-6);
    std::vector<double> row(8);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < 8; ++c) expected(r, c) = row[static_cast<std::size_t>(c)] = u(rng);
      writer.append_interface_loads(r * 1e-6, (r + 1) * 1e-6, row);
      if (r == 5000) writer.flush();
    }
    EXPECT_THROW(writer.start_interface_loads(nodes, 1, 1e-6), std::logic_error);
    EXPECT_THROW(writer.append_interface_loads(1.0, 2.0, std::vector<double>(7)),
                 std::invalid_argument);
    EXPECT_THROW(writer.append_interface_loads(2.0, 2.0, std::vector<double>(8)),
                 std::invalid_argument);
  }
  const StoredResults r = read_results(path);
  ASSERT_TRUE(r.interface_loads.has_value());
  EXPECT_TRUE(r.interface_loads->force == expected);
  EXPECT_EQ(r.interface_loads->t_end.back(), rows * 1e-6);
}

TEST(ResultsWriterInterfaceLoads, RefusesBadArguments) {
  const FeMesh mesh = test::structured_rectangle(2.0, 1.0, 2, 1, 1);
  ResultsWriter writer(output_file("interface_bad"), meta(), mesh);
  EXPECT_THROW(writer.append_interface_loads(0.0, 1.0, std::vector<double>(2)), std::logic_error);
  EXPECT_THROW(writer.start_interface_loads({}, 1, 1e-6), std::invalid_argument);
  EXPECT_THROW(writer.start_interface_loads({2, 1}, 1, 1e-6), std::invalid_argument);
  EXPECT_THROW(writer.start_interface_loads({6}, 1, 1e-6), std::invalid_argument);
  EXPECT_THROW(writer.start_interface_loads({1}, 0, 1e-6), std::invalid_argument);
  EXPECT_THROW(writer.start_interface_loads({1}, 1, 0.0), std::invalid_argument);
  // A file without the record reads as none.
  writer.close();
  EXPECT_FALSE(read_results(writer.h5_path()).interface_loads.has_value());
}

}  // namespace
}  // namespace iw

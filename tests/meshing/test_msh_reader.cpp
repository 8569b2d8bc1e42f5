// Regression tests of the .msh reader (meshing/msh_reader.cpp) through mesh_body: malformed
// files found by tests/fuzz (docs/fuzzing.md) and their neighbours get an InputError naming the
// file, the line and what is wrong, never a crash; MSH 2.2 ASCII files still read.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "meshing/wall_mesher.h"

namespace iw {
namespace {

namespace fs = std::filesystem;

std::string write_file(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(IW_BINARY_DIR) / "test_tmp" / "msh_reader";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

FeMesh read(const std::string& path, int order = 1) {
  GeometrySpec g;
  g.type = GeometryType::msh_file;
  g.file = path;
  return mesh_body(g, order, "");
}

// The message of the InputError that reading `bytes` as `name` gives (empty: none thrown).
std::string error_of(const std::string& name, const std::string& bytes) {
  const std::string path = write_file(name, bytes);
  try {
    read(path);
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  ADD_FAILURE() << name << ": no InputError";
  return "";
}

void expect_has(const std::string& text, const std::vector<std::string>& parts) {
  for (const std::string& p : parts) EXPECT_NE(text.find(p), std::string::npos) << text;
}

const std::string kHeader = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

// One triangle on surface 1, nodes 1..3.
const std::string kNodes = "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n";
const std::string kElements = "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 3\n$EndElements\n";

TEST(MshReader, OneTriangleReads) {
  const FeMesh m = read(write_file("one.msh", kHeader + kNodes + kElements));
  EXPECT_EQ(m.n_nodes(), 3);
  EXPECT_EQ(m.n_elements(), 1);
}

// Found by fuzz_msh_reader: Gmsh 4.8's own reader dereferenced a bad iterator (SEGV) on a
// physical name of dimension 6.
TEST(MshReader, PhysicalNameOfDimensionSixIsAnError) {
  const std::string text = kHeader + "$PhysicalNames\n2\n1 2 \"bottom\"\n6 3 \"body\"\n" +
                           "$EndPhysicalNames\n" + kNodes + kElements;
  expect_has(error_of("names_dim6.msh", text),
             {"line 7", "dimension of a physical name must be between 0 and 3 (got 6)"});
}

TEST(MshReader, BadNumbersNameTheLine) {
  std::string text = kHeader + kNodes + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 1d3\n$EndElements\n";
  expect_has(error_of("bad_node_tag.msh", text),
             {"line 17", "expected a node tag of an element (an integer), got '1d3'"});
  text =
      kHeader + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 nan 0\n0 1 0\n$EndNodes\n" + kElements;
  expect_has(error_of("nan_coordinate.msh", text), {"line 11", "node coordinate is not finite"});
}

TEST(MshReader, HugeCountsAreRefusedBeforeAnyAllocation) {
  const std::string text =
      kHeader + "$Nodes\n1 1000000000000 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n" +
      kElements;
  expect_has(error_of("huge_count.msh", text),
             {"line 5", "number of nodes must be between 0 and 2147483647"});
}

TEST(MshReader, CountsMustMatchTheBlocks) {
  const std::string text =
      kHeader + "$Nodes\n1 4 1 3\n2 1 0 3\n1\n2\n3\n0 0 0\n1 0 0\n0 1 0\n$EndNodes\n" + kElements;
  expect_has(error_of("count_mismatch.msh", text),
             {"$Nodes header counts 4 nodes, the blocks hold 3"});
}

TEST(MshReader, ReferencesAreChecked) {
  expect_has(error_of("missing_node.msh",
                      kHeader + kNodes + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 99\n$EndElements\n"),
             {"element 1 uses node 99, which $Nodes does not define"});
  expect_has(error_of("repeated_node.msh",
                      kHeader + kNodes + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 2 2\n$EndElements\n"),
             {"element 1 uses node 2 twice"});
  expect_has(error_of("duplicate_node.msh",
                      kHeader + "$Nodes\n1 3 1 3\n2 1 0 3\n1\n2\n2\n0 0 0\n1 0 0\n0 1 0\n" +
                          "$EndNodes\n" + kElements),
             {"line 9", "node 2 defined twice"});
  expect_has(error_of("undeclared_entity.msh",
                      kHeader + "$Entities\n0 0 1 0\n7 0 0 0 1 1 0 0 0\n$EndEntities\n" + kNodes +
                          kElements),
             {"entity of dimension 2 and tag 1, which $Entities does not define"});
}

TEST(MshReader, TypesAndVersionsOutsideTheSupportedSetAreNamed) {
  expect_has(error_of("type_in_wrong_block.msh",
                      kHeader + kNodes + "$Elements\n1 1 1 1\n1 1 2 1\n1 1 2 3\n$EndElements\n"),
             {"element type 2 (Triangle 3) in a block of dimension 1"});
  expect_has(error_of("unknown_type.msh",
                      kHeader + kNodes + "$Elements\n1 1 1 1\n2 1 77 1\n1 1 2 3\n$EndElements\n"),
             {"unknown element type 77"});
  expect_has(error_of("v40.msh", "$MeshFormat\n4 0 8\n$EndMeshFormat\n" + kNodes + kElements),
             {"MSH format version 4 is not supported"});
  expect_has(error_of("v22_binary.msh", "$MeshFormat\n2.2 1 8\n$EndMeshFormat\n"),
             {"MSH format version 2.2 binary is not supported"});
}

TEST(MshReader, TruncatedBinaryFileIsAnError) {
  std::string text = "$MeshFormat\n4.1 1 8\n";
  text += std::string("\x01\x00\x00\x00", 4);
  text += "\n$EndMeshFormat\n$Nodes\n";
  text += std::string("\x01\x00\x00\x00\x00", 5);
  expect_has(error_of("truncated_binary.msh", text),
             {"file ends inside the number of node blocks"});
}

TEST(MshReader, UnknownSectionsAreSkippedAndASecondNodesSectionIsNot) {
  const FeMesh m = read(write_file(
      "comments.msh", kHeader + "$Comments\nmade by hand\n$EndComments\n" + kNodes + kElements));
  EXPECT_EQ(m.n_elements(), 1);
  expect_has(error_of("two_nodes.msh", kHeader + kNodes + kNodes + kElements),
             {"a second $Nodes section"});
}

TEST(MshReader, Msh22AsciiReadsWithItsPhysicalGroups) {
  const std::string text =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n1 4 \"left\"\n"
      "$EndPhysicalNames\n$Nodes\n4\n1 0 0 0\n2 2 0 0\n3 2 1 0\n4 0 1 0\n$EndNodes\n"
      "$Elements\n3\n1 1 2 4 4 4 1\n2 2 2 1 1 1 2 3\n3 2 2 1 1 1 3 4\n$EndElements\n";
  const FeMesh m = read(write_file("v22.msh", text), 2);
  EXPECT_EQ(m.n_elements(), 2);
  EXPECT_EQ(m.n_nodes(), 9);
  ASSERT_TRUE(m.edge_sets.count("left"));
  EXPECT_EQ(m.edge_sets.at("left").rows(), 1);
  EXPECT_EQ(m.edge_sets.at("left").cols(), 3);
}

}  // namespace
}  // namespace iw

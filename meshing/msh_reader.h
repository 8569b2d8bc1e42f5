// The Gmsh .msh file reader of iw_meshing: parses the bytes of a .msh file (MSH 4.1 ASCII or
// binary, MSH 2.2 ASCII) with every count, tag, type and reference checked, then builds the
// current Gmsh model from the result through Gmsh's API. Gmsh's own file reader is never given
// a user's file: it crashes on malformed input (found by tests/fuzz, docs/fuzzing.md). Internal
// to iw_meshing: only meshing/*.cpp include it.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace iw {

/// One model entity of the file (a point, curve, surface or volume) and its physical tags.
struct MshEntity {
  int dim = 0;
  int tag = 0;
  std::vector<int> physical;
};

/// Nodes classified on one entity: tags and x, y, z of each.
struct MshNodeBlock {
  int dim = 0;
  int entity = 0;
  std::vector<std::size_t> tags;
  std::vector<double> xyz;
};

/// Elements of one type on one entity: tags and the node tags of each, concatenated.
struct MshElementBlock {
  int dim = 0;
  int entity = 0;
  int type = 0;  ///< Gmsh element type number: 1 line, 2 triangle, 8 line3, 9 triangle6, 15 point
  std::vector<std::size_t> tags;
  std::vector<std::size_t> nodes;
};

/// The content of a .msh file that mesh_body uses.
struct MshData {
  std::vector<MshEntity> entities;
  std::vector<MshNodeBlock> node_blocks;
  std::vector<MshElementBlock> element_blocks;
  std::map<std::pair<int, int>, std::string> physical_names;  ///< (dim, tag) -> name
};

/// Parses `bytes`, the content of a .msh file; `source` names it in messages. Throws InputError
/// "SOURCE: line N: what is wrong" for anything it cannot take: another MSH version, a wrong
/// count, a tag out of range (1..2147483647) or repeated, an element of another type than points,
/// 2- and 3-node lines, 3- and 6-node triangles (the message names the type), an element whose
/// node is missing or repeated, a non-finite coordinate, or a truncated file. Unknown sections
/// are skipped.
MshData parse_msh(std::string_view bytes, const std::string& source);

/// Adds `data` to the current Gmsh model as discrete entities with their nodes, elements and
/// physical groups. Call inside a GmshSession (meshing/gmsh_session.h), after gmsh::model::add.
void add_to_gmsh_model(const MshData& data);

}  // namespace iw

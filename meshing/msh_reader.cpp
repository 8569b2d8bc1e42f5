// parse_msh and add_to_gmsh_model: a strict reader of the .msh formats that mesh_body accepts
// (MSH 4.1 ASCII and binary, MSH 2.2 ASCII; layouts as documented in the Gmsh reference manual,
// section "MSH file format"), and the transfer of what it read into a Gmsh model.
#include "meshing/msh_reader.h"

#include <gmsh.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <tuple>
#include <unordered_set>

#include "core/error.h"

namespace iw {

namespace {

constexpr long long kMaxTag = INT_MAX;

struct ElementKind {
  int type;
  int dim;
  int nodes;
  const char* name;
};

// Gmsh's element types up to order 2, with their names as Gmsh gives them.
constexpr ElementKind kKinds[] = {
    {1, 1, 2, "Line 2"},           {2, 2, 3, "Triangle 3"},       {3, 2, 4, "Quadrilateral 4"},
    {4, 3, 4, "Tetrahedron 4"},    {5, 3, 8, "Hexahedron 8"},     {6, 3, 6, "Prism 6"},
    {7, 3, 5, "Pyramid 5"},        {8, 1, 3, "Line 3"},           {9, 2, 6, "Triangle 6"},
    {10, 2, 9, "Quadrilateral 9"}, {11, 3, 10, "Tetrahedron 10"}, {12, 3, 27, "Hexahedron 27"},
    {13, 3, 18, "Prism 18"},       {14, 3, 14, "Pyramid 14"},     {15, 0, 1, "Point"},
    {16, 2, 8, "Quadrilateral 8"}, {17, 3, 20, "Hexahedron 20"},  {18, 3, 15, "Prism 15"},
    {19, 3, 13, "Pyramid 13"},
};

const ElementKind* kind_of(long long type) {
  for (const ElementKind& k : kKinds)
    if (k.type == type) return &k;
  return nullptr;
}

std::string type_text(const ElementKind& k) {
  return std::string("element type ")
      .append(std::to_string(k.type))
      .append(" (")
      .append(k.name)
      .append(")");
}

class Reader {
 public:
  Reader(std::string_view s, std::string source) : s_(s), source_(std::move(source)) {}

  MshData read() {
    read_header();
    while (true) {
      skip_space();
      if (pos_ >= s_.size()) break;
      const std::size_t at = pos_;
      const std::string_view section = token();
      if (section.empty() || section.front() != '$')
        fail_at(at, "expected a section such as $Nodes (got '" + printable(section) + "')");
      const std::string name(section.substr(1));
      if (name == "PhysicalNames") {
        once(seen_names_, at, name);
        read_physical_names();
      } else if (name == "Entities") {
        once(seen_entities_, at, name);
        if (v22_) fail_at(at, "$Entities in an MSH 2.2 file");
        read_entities();
      } else if (name == "Nodes") {
        once(seen_nodes_, at, name);
        v22_ ? read_nodes_22() : read_nodes_41();
      } else if (name == "Elements") {
        once(seen_elements_, at, name);
        v22_ ? read_elements_22() : read_elements_41();
      } else if (name == "PartitionedEntities") {
        fail_at(at, "partitioned meshes are not supported (save the mesh unpartitioned)");
      } else if (name.rfind("End", 0) == 0) {
        fail_at(at, "'" + printable(section) + "' without its opening section");
      } else {
        skip_section(name, at);
        continue;
      }
      expect_end(name);
    }
    if (!seen_nodes_) fail_at(s_.size(), "no $Nodes section");
    if (!seen_elements_) fail_at(s_.size(), "no $Elements section");
    check_references();
    return std::move(data_);
  }

 private:
  // ------------------------------------------------------------------------- messages

  std::size_t line_of(std::size_t at) const {
    at = std::min(at, s_.size());
    return 1 + static_cast<std::size_t>(
                   std::count(s_.begin(), s_.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  }

  [[noreturn]] void fail_at(std::size_t at, const std::string& what) const {
    throw InputError(source_ + ": line " + std::to_string(line_of(at)) + ": " + what);
  }
  [[noreturn]] void fail(const std::string& what) const { fail_at(pos_, what); }

  // A token for a message: at most 40 characters, control and non-ASCII bytes as '?'.
  static std::string printable(std::string_view t) {
    std::string out(t.substr(0, 40));
    for (char& c : out)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
    if (t.size() > 40) out += "...";
    return out;
  }

  // The element types mesh_body takes; the others are refused with a message naming them.
  void check_supported(const ElementKind& k, std::size_t at) const {
    const bool ok = (k.dim == 0 && k.type == 15) || (k.dim == 1 && (k.type == 1 || k.type == 8)) ||
                    (k.dim == 2 && (k.type == 2 || k.type == 9));
    if (ok) return;
    if (k.dim == 3)
      fail_at(at,
              "contains 3D elements (" + type_text(k) + "); only 2D triangle meshes are supported");
    if (k.dim == 2)
      fail_at(at, type_text(k) + " is not supported; only 3-node and 6-node triangles are");
    fail_at(at, type_text(k) + " on a curve is not supported; only 2- and 3-node lines are");
  }

  void once(bool& seen, std::size_t at, const std::string& name) const {
    if (seen) fail_at(at, "a second $" + name + " section");
    seen = true;
  }

  // --------------------------------------------------------------------------- ASCII

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

  void skip_space() {
    while (pos_ < s_.size() && is_space(s_[pos_])) ++pos_;
  }

  std::string_view token() {
    skip_space();
    const std::size_t begin = pos_;
    while (pos_ < s_.size() && !is_space(s_[pos_])) ++pos_;
    return s_.substr(begin, pos_ - begin);
  }

  long long integer(const char* what, long long lo, long long hi) {
    const std::size_t at = (skip_space(), pos_);
    const std::string_view t = token();
    if (t.empty()) fail_at(at, std::string("file ends where ") + what + " was expected");
    long long v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size())
      fail_at(at, std::string("expected ") + what + " (an integer), got '" + printable(t) + "'");
    if (v < lo || v > hi)
      fail_at(at, std::string(what) + " must be between " + std::to_string(lo) + " and " +
                      std::to_string(hi) + " (got " + std::to_string(v) + ")");
    return v;
  }

  double real(const char* what) {
    const std::size_t at = (skip_space(), pos_);
    const std::string_view t = token();
    if (t.empty()) fail_at(at, std::string("file ends where ") + what + " was expected");
    double v = 0.0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || end != t.data() + t.size())
      fail_at(at, std::string("expected ") + what + " (a number), got '" + printable(t) + "'");
    if (!std::isfinite(v)) fail_at(at, std::string(what) + " is not finite");
    return v;
  }

  void expect_end(const std::string& name) {
    const std::size_t at = (skip_space(), pos_);
    const std::string_view t = token();
    if (t != "$End" + name)
      fail_at(at, "expected $End" + name + " (got '" + printable(t) + "'; a count in the $" + name +
                      " section may be wrong)");
  }

  void skip_section(const std::string& name, std::size_t at) {
    const std::string end = "\n$End" + name;
    const std::size_t found = s_.find(end, pos_);
    if (found == std::string_view::npos)
      fail_at(at, "$" + printable(name) + " without $End" + printable(name));
    pos_ = found + end.size();
  }

  // -------------------------------------------------------------------------- binary

  // After a section name, binary data starts past the end of that line.
  void start_binary() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r')) ++pos_;
    if (pos_ >= s_.size() || s_[pos_] != '\n')
      fail("expected the end of the line before binary data");
    ++pos_;
  }

  template <class T>
  T raw(const char* what) {
    if (s_.size() - pos_ < sizeof(T)) fail(std::string("file ends inside ") + what);
    T v;
    std::memcpy(&v, s_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  // Numbers of the current section, ASCII or binary; `wide` is a size_t field in binary files.
  long long number(const char* what, long long lo, long long hi, bool wide) {
    if (!binary_) return integer(what, lo, hi);
    const std::size_t at = pos_;
    long long v = 0;
    if (wide) {
      const auto u = raw<std::uint64_t>(what);
      if (u > static_cast<std::uint64_t>(LLONG_MAX))
        fail_at(at, std::string(what) + " is out of range");
      v = static_cast<long long>(u);
    } else {
      v = raw<std::int32_t>(what);
    }
    if (v < lo || v > hi)
      fail_at(at, std::string(what) + " must be between " + std::to_string(lo) + " and " +
                      std::to_string(hi) + " (got " + std::to_string(v) + ")");
    return v;
  }

  double coordinate(const char* what) {
    if (!binary_) return real(what);
    const std::size_t at = pos_;
    const double v = raw<double>(what);
    if (!std::isfinite(v)) fail_at(at, std::string(what) + " is not finite");
    return v;
  }

  // --------------------------------------------------------------------------- sections

  void read_header() {
    skip_space();
    const std::size_t at = pos_;
    const std::string_view first = token();
    if (first != "$MeshFormat")
      fail_at(at, "not a Gmsh .msh file (first line '" + printable(first) +
                      "', expected '$MeshFormat')");
    const std::size_t version_at = (skip_space(), pos_);
    const std::string_view version = token();
    const long long file_type = integer("the file type", 0, 1);
    const long long data_size = integer("the data size", 1, 64);
    if (version == "4.1") {
      v22_ = false;
    } else if (version == "2.2" && file_type == 0) {
      v22_ = true;
    } else {
      fail_at(version_at, "MSH format version " + printable(version) +
                              (file_type == 1 ? " binary" : "") +
                              " is not supported (supported: 4.1 ASCII or binary, 2.2 ASCII; "
                              "save the mesh again with Gmsh)");
    }
    binary_ = file_type == 1;
    if (binary_) {
      if (data_size != 8)
        fail("binary .msh files must have data size 8 (got " + std::to_string(data_size) + ")");
      start_binary();
      if (raw<std::int32_t>("the byte order mark") != 1)
        fail("big-endian binary .msh files are not supported");
    }
    expect_end("MeshFormat");
  }

  void read_physical_names() {
    const long long n = integer("the number of physical names", 0, kMaxTag);
    for (long long i = 0; i < n; ++i) {
      const int dim = static_cast<int>(integer("the dimension of a physical name", 0, 3));
      const int tag = static_cast<int>(integer("the tag of a physical name", 1, kMaxTag));
      skip_space();
      if (pos_ >= s_.size() || s_[pos_] != '"') fail("expected a physical name in double quotes");
      const std::size_t close = s_.find('"', pos_ + 1);
      const std::size_t eol = s_.find('\n', pos_ + 1);
      if (close == std::string_view::npos || (eol != std::string_view::npos && eol < close))
        fail("physical name without its closing quote on the same line");
      const std::string_view name = s_.substr(pos_ + 1, close - pos_ - 1);
      if (name.empty()) fail("empty physical name");
      if (std::any_of(name.begin(), name.end(),
                      [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
        fail("physical name with control characters");
      if (!data_.physical_names.emplace(std::pair(dim, tag), std::string(name)).second)
        fail("a second name for the physical group of dimension " + std::to_string(dim) +
             " and tag " + std::to_string(tag));
      pos_ = close + 1;
    }
  }

  MshEntity& add_entity(int dim, int tag, std::size_t at) {
    if (!entity_index_.emplace(std::pair(dim, tag), data_.entities.size()).second)
      fail_at(at, "entity of dimension " + std::to_string(dim) + " and tag " + std::to_string(tag) +
                      " defined twice");
    data_.entities.push_back({dim, tag, {}});
    return data_.entities.back();
  }

  // The entity a node or element block refers to; MSH 2.2 files and 4.1 files without
  // $Entities name entities only there, so they are created on first use.
  void use_entity(int dim, int tag, std::size_t at) {
    if (entity_index_.count(std::pair(dim, tag))) return;
    if (seen_entities_)
      fail_at(at, "refers to entity of dimension " + std::to_string(dim) + " and tag " +
                      std::to_string(tag) + ", which $Entities does not define");
    add_entity(dim, tag, at);
  }

  void read_entities() {
    if (binary_) start_binary();
    long long count[4];
    for (long long& c : count) c = number("the number of entities", 0, kMaxTag, true);
    for (int dim = 0; dim < 4; ++dim) {
      for (long long i = 0; i < count[dim]; ++i) {
        const std::size_t at = (binary_ ? pos_ : (skip_space(), pos_));
        const int tag = static_cast<int>(number("an entity tag", 1, kMaxTag, false));
        MshEntity& e = add_entity(dim, tag, at);
        for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) coordinate("an entity bounding box");
        const long long n_physical = number("the number of physical tags", 0, kMaxTag, true);
        std::set<int> physical;
        for (long long k = 0; k < n_physical; ++k) {
          // Gmsh writes a negative tag for a group taken with the opposite orientation.
          const long long p = number("a physical tag", -kMaxTag, kMaxTag, false);
          if (p == 0) fail("a physical tag must not be 0");
          physical.insert(static_cast<int>(std::llabs(p)));
        }
        e.physical.assign(physical.begin(), physical.end());
        if (dim > 0) {
          const long long n_bounding = number("the number of bounding entities", 0, kMaxTag, true);
          for (long long k = 0; k < n_bounding; ++k)
            number("a bounding entity tag", -kMaxTag, kMaxTag, false);
        }
      }
    }
  }

  void add_node_tag(std::size_t tag, std::size_t at) {
    if (!node_tags_.insert(tag).second)
      fail_at(at, "node " + std::to_string(tag) + " defined twice");
  }

  void read_nodes_41() {
    if (binary_) start_binary();
    const long long blocks = number("the number of node blocks", 0, kMaxTag, true);
    const long long total = number("the number of nodes", 0, kMaxTag, true);
    number("the smallest node tag", 0, LLONG_MAX, true);
    number("the largest node tag", 0, LLONG_MAX, true);
    long long seen = 0;
    for (long long b = 0; b < blocks; ++b) {
      const std::size_t at = (binary_ ? pos_ : (skip_space(), pos_));
      MshNodeBlock block;
      block.dim = static_cast<int>(number("the dimension of a node block", 0, 3, false));
      block.entity = static_cast<int>(number("the entity tag of a node block", 1, kMaxTag, false));
      const long long parametric = number("the parametric flag", 0, 1, false);
      const long long n = number("the number of nodes in a block", 0, total - seen, true);
      use_entity(block.dim, block.entity, at);
      seen += n;
      for (long long i = 0; i < n; ++i) {
        const std::size_t tag_at = binary_ ? pos_ : (skip_space(), pos_);
        const auto tag = static_cast<std::size_t>(number("a node tag", 1, kMaxTag, true));
        add_node_tag(tag, tag_at);
        block.tags.push_back(tag);
      }
      const int extra = parametric == 1 ? block.dim : 0;  // u, (u, v) or (u, v, w)
      for (long long i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) block.xyz.push_back(coordinate("a node coordinate"));
        for (int k = 0; k < extra; ++k) coordinate("a parametric coordinate");
      }
      data_.node_blocks.push_back(std::move(block));
    }
    if (seen != total)
      fail("the $Nodes header counts " + std::to_string(total) + " nodes, the blocks hold " +
           std::to_string(seen));
  }

  void read_element_list(MshElementBlock& block, const ElementKind& kind, long long n) {
    for (long long i = 0; i < n; ++i) {
      const std::size_t at = binary_ ? pos_ : (skip_space(), pos_);
      const auto tag = static_cast<std::size_t>(number("an element tag", 1, kMaxTag, true));
      if (!element_tags_.insert(tag).second)
        fail_at(at, "element " + std::to_string(tag) + " defined twice");
      block.tags.push_back(tag);
      read_element_nodes(block, kind, tag, at);
    }
  }

  void read_element_nodes(MshElementBlock& block, const ElementKind& kind, std::size_t tag,
                          std::size_t at) {
    const std::size_t first = block.nodes.size();
    for (int k = 0; k < kind.nodes; ++k) {
      const auto node =
          static_cast<std::size_t>(number("a node tag of an element", 1, kMaxTag, true));
      for (std::size_t j = first; j < block.nodes.size(); ++j)
        if (block.nodes[j] == node)
          fail_at(at, "element " + std::to_string(tag) + " uses node " + std::to_string(node) +
                          " twice");
      block.nodes.push_back(node);
    }
  }

  void read_elements_41() {
    if (binary_) start_binary();
    const long long blocks = number("the number of element blocks", 0, kMaxTag, true);
    const long long total = number("the number of elements", 0, kMaxTag, true);
    number("the smallest element tag", 0, LLONG_MAX, true);
    number("the largest element tag", 0, LLONG_MAX, true);
    long long seen = 0;
    for (long long b = 0; b < blocks; ++b) {
      const std::size_t at = (binary_ ? pos_ : (skip_space(), pos_));
      MshElementBlock block;
      block.dim = static_cast<int>(number("the dimension of an element block", 0, 3, false));
      block.entity =
          static_cast<int>(number("the entity tag of an element block", 1, kMaxTag, false));
      const long long type = number("an element type", 1, kMaxTag, false);
      const long long n = number("the number of elements in a block", 0, total - seen, true);
      const ElementKind* kind = kind_of(type);
      if (kind == nullptr) fail_at(at, "unknown element type " + std::to_string(type));
      if (kind->dim != block.dim)
        fail_at(at, type_text(*kind) + " in a block of dimension " + std::to_string(block.dim));
      check_supported(*kind, at);
      use_entity(block.dim, block.entity, at);
      block.type = kind->type;
      seen += n;
      read_element_list(block, *kind, n);
      data_.element_blocks.push_back(std::move(block));
    }
    if (seen != total)
      fail("the $Elements header counts " + std::to_string(total) + " elements, the blocks hold " +
           std::to_string(seen));
  }

  void read_nodes_22() {
    const long long n = integer("the number of nodes", 0, kMaxTag);
    // MSH 2.2 does not classify nodes: they go on one surface entity of their own.
    MshNodeBlock block;
    block.dim = 2;
    block.entity = 0;  // given a free tag in check_references
    for (long long i = 0; i < n; ++i) {
      const std::size_t at = (skip_space(), pos_);
      const auto tag = static_cast<std::size_t>(integer("a node tag", 1, kMaxTag));
      add_node_tag(tag, at);
      block.tags.push_back(tag);
      for (int k = 0; k < 3; ++k) block.xyz.push_back(real("a node coordinate"));
    }
    data_.node_blocks.push_back(std::move(block));
  }

  void read_elements_22() {
    const long long n = integer("the number of elements", 0, kMaxTag);
    std::map<std::tuple<int, int, int>, std::size_t> block_of;  // (dim, entity, type) -> block
    std::map<std::pair<int, int>, std::set<int>> physical;      // entity -> physical tags
    for (long long i = 0; i < n; ++i) {
      const std::size_t at = (skip_space(), pos_);
      const auto tag = static_cast<std::size_t>(integer("an element tag", 1, kMaxTag));
      if (!element_tags_.insert(tag).second)
        fail_at(at, "element " + std::to_string(tag) + " defined twice");
      const long long type = integer("an element type", 1, kMaxTag);
      const ElementKind* kind = kind_of(type);
      if (kind == nullptr) fail_at(at, "unknown element type " + std::to_string(type));
      check_supported(*kind, at);
      const long long n_tags = integer("the number of element tags", 0, 100);
      long long group = 0, entity = 1;
      for (long long k = 0; k < n_tags; ++k) {
        const long long t = integer("an element tag", -kMaxTag, kMaxTag);
        if (k == 0) group = t;
        if (k == 1) entity = t;
      }
      if (entity < 1) fail_at(at, "element " + std::to_string(tag) + " has an entity tag below 1");
      const auto key = std::tuple(kind->dim, static_cast<int>(entity), kind->type);
      auto it = block_of.find(key);
      if (it == block_of.end()) {
        it = block_of.emplace(key, data_.element_blocks.size()).first;
        data_.element_blocks.push_back({kind->dim, static_cast<int>(entity), kind->type, {}, {}});
        if (!entity_index_.count(std::pair(kind->dim, static_cast<int>(entity))))
          add_entity(kind->dim, static_cast<int>(entity), at);
      }
      MshElementBlock& block = data_.element_blocks[it->second];
      block.tags.push_back(tag);
      read_element_nodes(block, *kind, tag, at);
      if (group > 0)
        physical[std::pair(kind->dim, static_cast<int>(entity))].insert(static_cast<int>(group));
    }
    for (const auto& [key, tags] : physical)
      data_.entities[entity_index_.at(key)].physical.assign(tags.begin(), tags.end());
  }

  void check_references() {
    for (const MshElementBlock& block : data_.element_blocks)
      for (std::size_t i = 0; i < block.nodes.size(); ++i)
        if (!node_tags_.count(block.nodes[i])) {
          const ElementKind* kind = kind_of(block.type);
          const std::size_t element = block.tags[i / static_cast<std::size_t>(kind->nodes)];
          throw InputError(source_ + ": element " + std::to_string(element) + " uses node " +
                           std::to_string(block.nodes[i]) + ", which $Nodes does not define");
        }
    // The MSH 2.2 nodes' own surface: the first free surface tag.
    for (MshNodeBlock& block : data_.node_blocks) {
      if (block.entity != 0) continue;
      int tag = 1;
      while (entity_index_.count(std::pair(2, tag))) ++tag;
      add_entity(2, tag, s_.size());
      block.entity = tag;
    }
  }

  std::string_view s_;
  std::string source_;
  std::size_t pos_ = 0;
  bool v22_ = false, binary_ = false;
  bool seen_names_ = false, seen_entities_ = false, seen_nodes_ = false, seen_elements_ = false;
  MshData data_;
  std::map<std::pair<int, int>, std::size_t> entity_index_;
  std::unordered_set<std::size_t> node_tags_, element_tags_;
};

}  // namespace

MshData parse_msh(std::string_view bytes, const std::string& source) {
  return Reader(bytes, source).read();
}

void add_to_gmsh_model(const MshData& data) {
  std::map<std::pair<int, int>, std::vector<int>> groups;  // (dim, physical tag) -> entities
  for (const MshEntity& e : data.entities) {
    gmsh::model::addDiscreteEntity(e.dim, e.tag);
    for (const int p : e.physical) groups[std::pair(e.dim, p)].push_back(e.tag);
  }
  for (const MshNodeBlock& b : data.node_blocks)
    if (!b.tags.empty()) gmsh::model::mesh::addNodes(b.dim, b.entity, b.tags, b.xyz);
  for (const MshElementBlock& b : data.element_blocks)
    if (!b.tags.empty()) gmsh::model::mesh::addElementsByType(b.entity, b.type, b.tags, b.nodes);
  for (const auto& [key, entities] : groups) {
    gmsh::model::addPhysicalGroup(key.first, entities, key.second);
    const auto name = data.physical_names.find(key);
    if (name != data.physical_names.end())
      gmsh::model::setPhysicalName(key.first, key.second, name->second);
  }
}

}  // namespace iw

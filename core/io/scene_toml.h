// TOML plumbing for the scene loader: typed, located reading of a toml++ tree (every accessor
// checks the node's type, converts unit strings such as "5 cm" to SI, range-checks, and fails
// with one InputError line "FILE:LINE:COL: key.path: message"; unknown keys get the nearest
// valid key suggested), and the --set overrides that edit the tree before it is read.
// Internal to core/io: included by scene_loader.cpp and scene_loader_dem.cpp only (toml++ is a
// private dependency of iw_core); the readers the two share are declared at the end.
#pragma once

#include <toml++/toml.h>

#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/error.h"

namespace iw::scene_toml {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
using Names = std::vector<std::string_view>;

// ---------------------------------------------------------------------------- message helpers

// Shortest round-trip form, exponent without '+' and leading zeros (1e5, 3e-7), as a user
// would write it in TOML.
inline std::string fmt(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (const std::size_t e = s.find('e'); e != std::string::npos) {
    std::size_t d = e + 1;
    if (s[d] == '+')
      s.erase(d, 1);
    else if (s[d] == '-')
      ++d;
    while (d + 1 < s.size() && s[d] == '0') s.erase(d, 1);
  }
  return s;
}

// Four significant digits, for derived values the user did not type.
inline std::string fmt4(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 4);
  double rounded = v;
  std::from_chars(buf, r.ptr, rounded);
  return fmt(rounded);
}

template <class Seq>
inline std::string join(const Seq& items, std::string_view sep = ", ",
                        std::string_view quote = "") {
  std::string out;
  for (const auto& s : items) {
    if (!out.empty()) out += sep;
    out += quote;
    out += s;
    out += quote;
  }
  return out;
}

// Quoted for a message; long strings are cut so that one bad value cannot flood the terminal.
inline std::string in_quotes(std::string_view s) {
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size() && i < 60; ++i) {
    const unsigned char ch = static_cast<unsigned char>(s[i]);
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch < 0x20)
      out += "\\x" + std::string(1, "0123456789abcdef"[ch >> 4]) + "0123456789abcdef"[ch & 15];
    else
      out += static_cast<char>(ch);
  }
  return out + (s.size() > 60 ? "...\"" : "\"");
}

inline bool is_bare_key_char(char ch) {
  return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
         ch == '_' || ch == '-';
}

inline std::string key_text(std::string_view key) {
  const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), is_bare_key_char);
  return bare ? std::string(key) : in_quotes(key);
}

inline std::string describe(const toml::node& n) {
  if (const auto* s = n.as_string()) return "string " + in_quotes(s->get());
  if (const auto* i = n.as_integer()) return "integer " + std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return "float " + fmt(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "boolean true" : "boolean false";
  if (const auto* a = n.as_array())
    return "array of " + std::to_string(a->size()) + (a->size() == 1 ? " value" : " values");
  if (n.is_table()) return "table";
  return "date/time";
}

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  auto lower = [](char ch) { return (ch >= 'A' && ch <= 'Z') ? static_cast<char>(ch + 32) : ch; };
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t subst = prev[j - 1] + (lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, subst});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// ------------------------------------------------------------------------ quantities and units

struct Unit {
  std::string_view name;
  double to_si;
};
struct Quantity {
  std::string_view si;  // "" = dimensionless: no unit strings accepted
  std::vector<Unit> units;
};

inline const Quantity kRatio{"", {}};
inline const Quantity kLength{"m", {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}}};
inline const Quantity kPressure{"Pa", {{"Pa", 1.0}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}}};
inline const Quantity kDensity{"kg/m3", {{"kg/m3", 1.0}, {"t/m3", 1e3}}};
inline const Quantity kTime{"s", {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}}};
inline const Quantity kForce{"N", {{"N", 1.0}, {"kN", 1e3}, {"MN", 1e6}}};
inline const Quantity kFrequency{"Hz", {{"Hz", 1.0}}};
inline const Quantity kAcceleration{"m/s2", {{"m/s2", 1.0}}};
inline const Quantity kRate{"1/s", {{"1/s", 1.0}}};
inline const Quantity kVelocity{"m/s", {{"m/s", 1.0}, {"km/h", 1.0 / 3.6}}};
inline const Quantity kAngularVelocity{"rad/s", {{"rad/s", 1.0}}};
// Contact stiffness per unit disc thickness: N/m per m, dimensionally N/m2.
inline const Quantity kStiffnessPerThickness{
    "N/m2", {{"N/m2", 1.0}, {"kN/m2", 1e3}, {"MN/m2", 1e6}, {"GN/m2", 1e9}}};
// Subgrade modulus: base pressure per unit settlement, Pa/m = N/m3.
inline const Quantity kSubgradeModulus{
    "N/m3", {{"N/m3", 1.0}, {"kN/m3", 1e3}, {"MN/m3", 1e6}, {"Pa/m", 1.0}}};

inline std::string unit_list(const Quantity& q) {
  std::vector<std::string_view> names;
  for (const Unit& u : q.units) names.push_back(u.name);
  return "allowed units: " + join(names);
}

// Bounds of an accepted value; open ends exclude the bound itself.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
};
// (0, hi], [lo, hi] and [lo, hi)
inline constexpr Range positive(double hi) {
  return {0.0, hi, true, false};
}
inline constexpr Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
inline constexpr Range half_open(double lo, double hi) {
  return {lo, hi, false, true};
}

inline std::optional<std::string> range_violation(double v, const Range& r) {
  if (v < r.lo || (r.lo_open && v == r.lo))
    return std::string("must be ") + (r.lo_open ? "> " : ">= ") + fmt(r.lo);
  if (v > r.hi || (r.hi_open && v == r.hi))
    return std::string("must be ") + (r.hi_open ? "< " : "<= ") + fmt(r.hi);
  return std::nullopt;
}

// -------------------------------------------------------------------- locations and failures

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  // Nodes that a --set produced, with the --set text that produced them.
  std::unordered_map<const toml::node*, std::string> from_set;

  std::string where(const toml::node* n, const toml::source_region* src = nullptr) const {
    if (n != nullptr)
      if (auto it = from_set.find(n); it != from_set.end()) return "--set " + it->second + ": ";
    const toml::source_region* r = src != nullptr ? src : (n != nullptr ? &n->source() : nullptr);
    if (r != nullptr && r->begin.line > 0)
      return file_ + ":" + std::to_string(r->begin.line) + ":" + std::to_string(r->begin.column) +
             ": ";
    return file_ + ": ";
  }

  [[noreturn]] void fail(const toml::node* n, const std::string& path, const std::string& msg,
                         const toml::source_region* src = nullptr) const {
    throw InputError(where(n, src) + path + ": " + msg);
  }

 private:
  std::string file_;
};

// ------------------------------------------------------------------------- value conversion

// "VALUE UNIT" (space optional) converted to SI.
inline double parse_unit_string(const Checker& c, const toml::node& n, const std::string& path,
                                std::string_view text, const Quantity& q) {
  auto trim = [](std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  };
  std::string_view t = trim(text);
  if (t.size() > 1 && t[0] == '+' && t[1] != '-') t.remove_prefix(1);  // from_chars takes no '+'
  double v = 0.0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc())
    c.fail(&n, path,
           "must be a number [" + std::string(q.si) + "] or a string \"VALUE UNIT\" (got " +
               describe(n) + "; " + unit_list(q) + ")");
  const std::string_view unit =
      trim(std::string_view(end, static_cast<std::size_t>(t.data() + t.size() - end)));
  if (unit.empty())
    c.fail(&n, path,
           in_quotes(text) + " has no unit (" + unit_list(q) +
               "; or write the number without quotes, in " + std::string(q.si) + ")");
  for (const Unit& u : q.units)
    if (u.name == unit) return v * u.to_si;
  c.fail(&n, path,
         "unknown unit " + in_quotes(unit) + " in " + in_quotes(text) + " (" + unit_list(q) + ")");
}

inline double to_number(const Checker& c, const toml::node& n, const std::string& path,
                        const Quantity& q, const Range& r) {
  double v = 0.0;
  std::string from;
  if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* s = n.as_string(); s != nullptr && !q.units.empty()) {
    v = parse_unit_string(c, n, path, s->get(), q);
    from = s->get();
  } else if (q.units.empty()) {
    c.fail(&n, path, "must be a number (got " + describe(n) + ")");
  } else {
    c.fail(&n, path,
           "must be a number [" + std::string(q.si) + "] or a string \"VALUE UNIT\" (got " +
               describe(n) + "; " + unit_list(q) + ")");
  }
  if (!std::isfinite(v)) c.fail(&n, path, "must be a finite number (got " + describe(n) + ")");
  if (auto m = range_violation(v, r))
    c.fail(&n, path,
           *m + " (got " + fmt(v) + (from.empty() ? "" : " from " + in_quotes(from)) +
               (q.si.empty() ? "" : ", unit " + std::string(q.si)) + ")");
  return v;
}

inline long long to_integer(const Checker& c, const toml::node& n, const std::string& path,
                            long long lo, long long hi) {
  const auto* i = n.as_integer();
  if (i == nullptr) c.fail(&n, path, "must be an integer (got " + describe(n) + ")");
  const long long v = i->get();
  if (v < lo)
    c.fail(&n, path, "must be >= " + std::to_string(lo) + " (got " + std::to_string(v) + ")");
  if (v > hi)
    c.fail(&n, path, "must be <= " + std::to_string(hi) + " (got " + std::to_string(v) + ")");
  return v;
}

inline std::size_t to_choice(const Checker& c, const toml::node& n, const std::string& path,
                             const Names& names) {
  const auto* s = n.as_string();
  if (s != nullptr)
    for (std::size_t k = 0; k < names.size(); ++k)
      if (s->get() == names[k]) return k;
  c.fail(&n, path,
         "must be one of " + join(names, ", ", "\"") + " (got " +
             (s != nullptr ? in_quotes(s->get()) : describe(n)) + ")");
}

inline Eigen::Vector2d to_vec2(const Checker& c, const toml::node& n, const std::string& path,
                               const Quantity& q, const Range& r) {
  const auto* a = n.as_array();
  if (a == nullptr || a->size() != 2)
    c.fail(&n, path,
           "must be an array [x, y] of 2 numbers" +
               (q.si.empty() ? std::string() : " [" + std::string(q.si) + "]") + " (got " +
               describe(n) + ")");
  return {to_number(c, *a->get(0), path + "[0]", q, r),
          to_number(c, *a->get(1), path + "[1]", q, r)};
}

// ------------------------------------------------------------------------------- table reader

// One TOML table being read: typed accessors that fail with the key's location, or the table's
// location when a required key is missing.
class TomlTable {
 public:
  TomlTable(const Checker& c, const toml::table& t, std::string path)
      : c_(c), t_(t), path_(std::move(path)) {}

  const Checker& checker() const { return c_; }
  const std::string& path() const { return path_; }
  std::string sub(std::string_view key) const {
    return path_.empty() ? key_text(key) : path_ + "." + key_text(key);
  }
  const toml::node* get(std::string_view key) const { return t_.get(key); }
  bool has(std::string_view key) const { return t_.contains(key); }

  [[noreturn]] void fail(std::string_view key, const std::string& msg) const {
    c_.fail(get(key), sub(key), msg);
  }
  [[noreturn]] void fail_here(const std::string& msg) const {
    c_.fail(&t_, path_.empty() ? "(top level)" : path_, msg);
  }
  // At the key when present (e.g. an empty array), else at the table.
  [[noreturn]] void fail_in(std::string_view key, const std::string& msg) const {
    c_.fail(has(key) ? get(key) : &t_, sub(key), msg);
  }
  [[noreturn]] void missing(std::string_view key, const std::string& what) const {
    c_.fail(&t_, sub(key), "required key missing (" + what + ")");
  }

  // Rejects the first key (in file order) not in `allowed`. `all` lists the keys of every
  // variant of this table (e.g. geometry types) so that a key of another variant is named as
  // such instead of being called unknown.
  void only(const Names& allowed, const std::string& variant = {}, const Names& all = {}) const {
    const toml::key* bad = nullptr;
    const toml::node* bad_node = nullptr;
    auto before = [](const toml::source_region& a, const toml::source_region& b) {
      return std::pair(a.begin.line, a.begin.column) < std::pair(b.begin.line, b.begin.column);
    };
    for (auto&& [k, v] : t_) {
      if (std::find(allowed.begin(), allowed.end(), k.str()) != allowed.end()) continue;
      if (bad == nullptr || before(k.source(), bad->source())) {
        bad = &k;
        bad_node = &v;
      }
    }
    if (bad == nullptr) return;
    const std::string list = allowed.empty() ? "none" : join(allowed);
    const std::string path = sub(bad->str());
    if (std::find(all.begin(), all.end(), bad->str()) != all.end())
      c_.fail(bad_node, path, "not allowed for " + variant + " (allowed: " + list + ")",
              &bad->source());
    std::string_view best;
    std::size_t best_d = 4;
    for (std::string_view cand : allowed) {
      const std::size_t d = edit_distance(bad->str(), cand);
      if (d < best_d && d < std::max(bad->str().size(), cand.size())) {
        best = cand;
        best_d = d;
      }
    }
    const std::string hint = best.empty() ? "" : "did you mean '" + std::string(best) + "'? ";
    c_.fail(bad_node, path, "unknown key (" + hint + "allowed: " + list + ")", &bad->source());
  }

  double num(std::string_view key, const Quantity& q, const Range& r) const {
    if (const toml::node* n = get(key)) return to_number(c_, *n, sub(key), q, r);
    missing(key, q.si.empty() ? "number" : "number, unit " + std::string(q.si));
  }
  double num_or(std::string_view key, const Quantity& q, const Range& r, double def) const {
    return has(key) ? num(key, q, r) : def;
  }
  long long integer_or(std::string_view key, long long lo, long long hi, long long def) const {
    const toml::node* n = get(key);
    return n != nullptr ? to_integer(c_, *n, sub(key), lo, hi) : def;
  }
  bool flag_or(std::string_view key, bool def) const {
    const toml::node* n = get(key);
    if (n == nullptr) return def;
    if (const auto* b = n->as_boolean()) return b->get();
    fail(key, "must be true or false (got " + describe(*n) + ")");
  }
  // Names, sets and paths: non-empty and free of control characters, since they end up in
  // file names, HDF5 group names and one-line messages.
  std::string str(std::string_view key, bool name_like = true) const {
    const toml::node* n = get(key);
    if (n == nullptr) missing(key, "string");
    const auto* s = n->as_string();
    if (s == nullptr) fail(key, "must be a string (got " + describe(*n) + ")");
    if (name_like && s->get().empty()) fail(key, "must not be empty");
    if (name_like && std::any_of(s->get().begin(), s->get().end(),
                                 [](char ch) { return static_cast<unsigned char>(ch) < 0x20; }))
      fail(key, "must not contain control characters (got " + in_quotes(s->get()) + ")");
    return s->get();
  }
  std::size_t choice(std::string_view key, const Names& names) const {
    if (const toml::node* n = get(key)) return to_choice(c_, *n, sub(key), names);
    missing(key, "one of " + join(names, ", ", "\""));
  }
  std::size_t choice_or(std::string_view key, const Names& names, std::size_t def) const {
    return has(key) ? choice(key, names) : def;
  }
  // A number (or "VALUE UNIT") or the word `word`; std::nullopt for the word, and when absent.
  std::optional<double> word_or_num(std::string_view key, std::string_view word, const Quantity& q,
                                    const Range& r) const {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    const auto* s = n->as_string();
    if (s != nullptr && s->get() == word) return std::nullopt;
    // A string that starts like a number is a unit string: its own messages are more precise.
    const bool numeric_string =
        s != nullptr && !q.units.empty() && !s->get().empty() &&
        std::string_view("0123456789+-. ").find(s->get().front()) != std::string_view::npos;
    if (n->is_integer() || n->is_floating_point() || numeric_string)
      return to_number(c_, *n, sub(key), q, r);
    fail(key, "must be \"" + std::string(word) + "\" or a number" +
                  (q.si.empty() ? std::string()
                                : " [" + std::string(q.si) + "] or a string \"VALUE UNIT\"") +
                  " (got " + describe(*n) + (q.si.empty() ? "" : "; " + unit_list(q)) + ")");
  }
  Eigen::Vector2d vec2(std::string_view key, const Quantity& q, const Range& r) const {
    if (const toml::node* n = get(key)) return to_vec2(c_, *n, sub(key), q, r);
    missing(key, "[x, y]" + (q.si.empty() ? std::string() : ", unit " + std::string(q.si)));
  }
  Eigen::Vector2d vec2_or(std::string_view key, const Quantity& q, const Range& r,
                          const Eigen::Vector2d& def) const {
    return has(key) ? vec2(key, q, r) : def;
  }
  const toml::array* array(std::string_view key) const {
    const toml::node* n = get(key);
    if (n == nullptr) return nullptr;
    if (const auto* a = n->as_array()) return a;
    fail(key, "must be an array (got " + describe(*n) + ")");
  }
  std::vector<double> num_array(std::string_view key, const Quantity& q, const Range& r) const {
    const toml::array* a = array(key);
    if (a == nullptr) missing(key, "array of numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i)
      out.push_back(to_number(c_, *a->get(i), sub(key) + "[" + std::to_string(i) + "]", q, r));
    return out;
  }
  // An array of [x, y] points, at least `min_points` of them.
  std::vector<Eigen::Vector2d> points(std::string_view key, const Quantity& q, const Range& r,
                                      std::size_t min_points) const {
    const toml::array* a = array(key);
    if (a == nullptr)
      missing(key, "array of [x, y] points, unit " + std::string(q.si) + ", at least " +
                       std::to_string(min_points));
    if (a->size() < min_points)
      fail(key, "needs at least " + std::to_string(min_points) + " points [x, y] (got " +
                    std::to_string(a->size()) + ")");
    std::vector<Eigen::Vector2d> out;
    for (std::size_t i = 0; i < a->size(); ++i)
      out.push_back(to_vec2(c_, *a->get(i), sub(key) + "[" + std::to_string(i) + "]", q, r));
    return out;
  }
  std::optional<TomlTable> table(std::string_view key) const {
    const toml::node* n = get(key);
    if (n == nullptr) return std::nullopt;
    if (const auto* t = n->as_table()) return TomlTable(c_, *t, sub(key));
    fail(key, "must be a table (got " + describe(*n) + ")");
  }
  // Calls fn(entry) for each table of an array of tables ([[key]]).
  template <class F>
  void each(std::string_view key, F&& fn) const {
    const toml::node* n = get(key);
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr)
      fail(key,
           "must be an array of tables, written [[" + sub(key) + "]] (got " + describe(*n) + ")");
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string p = sub(key) + "[" + std::to_string(i) + "]";
      const toml::node& e = *a->get(i);
      const toml::table* t = e.as_table();
      if (t == nullptr) c_.fail(&e, p, "must be a table (got " + describe(e) + ")");
      fn(TomlTable(c_, *t, p));
    }
  }

 private:
  const Checker& c_;
  const toml::table& t_;
  std::string path_;
};

// Rejects a second entry with the same name, pointing at the first.
class UniqueNames {
 public:
  void add(const TomlTable& t, const std::string& name) {
    auto [it, fresh] = first_.emplace(name, t.sub("name"));
    if (!fresh)
      t.fail("name", "duplicate name " + in_quotes(name) + " (first used at " + it->second + ")");
  }

 private:
  std::map<std::string, std::string> first_;
};

// --------------------------------------------------------------- text kept away from toml++

// toml++ 3.3 asks "is this whitespace?" of any code point it meets where TOML expects a
// separator, and its lookup answers some non-ASCII code points (U+00A1..U+0499, U+2FA6..U+339F,
// U+FC56..U+FEFE, among them common ones such as 'e acute', the degree sign and superscript
// digits) with __builtin_unreachable: undefined behaviour, found by tests/fuzz (toml++ issue
// 190, fixed upstream after 3.3). It asks only outside strings and comments, right after a
// backslash in a multi-line basic string, and at the first character after a line-ending
// backslash. TOML allows no non-ASCII character in the first two places, so refusing them first
// loses no valid scene; the third is valid TOML and gets a message with the \u escape to use.
struct TomlTextProblem {
  std::uint32_t line = 1, column = 1;  // 1-based; the column counts code points, as toml++'s
  std::string message;
};

// "U+00E9" for the UTF-8 sequence at text[i], or "byte 0xC3" when it is not valid UTF-8.
inline std::string code_point_text(std::string_view text, std::size_t i) {
  static constexpr char hex[] = "0123456789ABCDEF";
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  const std::size_t n = b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : b0 >= 0xC0 ? 2 : 0;
  std::uint32_t cp = n == 4 ? b0 & 0x07U : n == 3 ? b0 & 0x0FU : b0 & 0x1FU;
  bool valid = n != 0 && b0 < 0xF8 && i + n <= text.size();
  for (std::size_t k = 1; valid && k < n; ++k) {
    valid = (byte(i + k) & 0xC0U) == 0x80U;
    cp = (cp << 6) | (byte(i + k) & 0x3FU);
  }
  std::string out;
  if (!valid) {
    out = "byte 0x";
    out += hex[b0 >> 4];
    out += hex[b0 & 15];
    return out;
  }
  out = "U+";
  for (int shift = cp > 0xFFFF ? 20 : 12; shift >= 0; shift -= 4) out += hex[(cp >> shift) & 15U];
  return out;
}

// The first place in `text` where toml++ 3.3 would run into the defect above, if any.
inline std::optional<TomlTextProblem> find_toml_text_problem(std::string_view text) {
  enum class State { normal, comment, basic, literal, ml_basic, ml_literal };
  State state = State::normal;
  TomlTextProblem at;
  std::size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // a byte order mark, skipped by toml++ too
  const auto non_ascii = [&](std::size_t k) {
    return k < text.size() && static_cast<unsigned char>(text[k]) >= 0x80;
  };
  const auto count = [&](std::size_t k, char ch) {
    std::size_t n = 0;
    while (k + n < text.size() && text[k + n] == ch) ++n;
    return n;
  };
  // Moves to text[to], keeping line and column.
  const auto advance_to = [&](std::size_t to) {
    for (; i < to && i < text.size(); ++i) {
      const auto b = static_cast<unsigned char>(text[i]);
      if (b == '\n') {
        ++at.line;
        at.column = 1;
      } else if ((b & 0xC0U) != 0x80U) {
        ++at.column;
      }
    }
  };
  const auto problem = [&](std::size_t k, std::string message) {
    advance_to(k);
    at.message = std::move(message);
    return std::optional<TomlTextProblem>(at);
  };
  while (i < text.size()) {
    const char ch = text[i];
    switch (state) {
      case State::normal:
        if (non_ascii(i))
          return problem(i, code_point_text(text, i) +
                                " outside a quoted string or a comment (TOML allows non-ASCII "
                                "characters only there; quote the value, e.g. \"...\")");
        if (ch == '#') {
          state = State::comment;
        } else if (ch == '"' || ch == '\'') {
          const bool ml = count(i, ch) >= 3;
          state = ch == '"' ? (ml ? State::ml_basic : State::basic)
                            : (ml ? State::ml_literal : State::literal);
          if (ml) {
            advance_to(i + 3);
            continue;
          }
        }
        break;
      case State::comment:
        if (ch == '\n') state = State::normal;
        break;
      case State::basic:
      case State::literal:
        // A single-line string ends at its quote, or (an error toml++ reports) at the line end.
        if (ch == '\n' || (ch == '"' && state == State::basic) ||
            (ch == '\'' && state == State::literal)) {
          state = State::normal;
        } else if (ch == '\\' && state == State::basic && i + 1 < text.size() &&
                   text[i + 1] != '\n') {
          advance_to(i + 2);  // the escaped character cannot end the string
          continue;
        }
        break;
      case State::ml_basic:
      case State::ml_literal: {
        const char quote = state == State::ml_basic ? '"' : '\'';
        if (ch == quote) {
          // Three to five quotes end the string (up to two belong to its text); fewer are text.
          const std::size_t n = count(i, quote);
          if (n >= 3) state = State::normal;
          advance_to(i + std::min<std::size_t>(n, 5));
          continue;
        }
        if (ch != '\\' || state == State::ml_literal) break;
        if (non_ascii(i + 1))
          return problem(i + 1,
                         "unknown escape sequence: a backslash followed by " +
                             code_point_text(text, i + 1) +
                             " in a multi-line string (escapes: \\b \\t \\n \\f \\r "
                             "\\\" \\\\ \\uXXXX \\UXXXXXXXX, or a backslash ending the line)");
        std::size_t k = i + 1;
        bool line_break = false;
        while (k < text.size() &&
               (text[k] == ' ' || text[k] == '\t' || text[k] == '\r' || text[k] == '\n')) {
          line_break = line_break || text[k] == '\n';
          ++k;
        }
        if (k > i + 1 && non_ascii(k))
          return problem(k, line_break
                                ? code_point_text(text, k) +
                                      " right after a line-ending backslash in a multi-line "
                                      "string is not supported by the TOML reader (toml++ 3.3); "
                                      "write it as a \\u escape or start the line with an ASCII "
                                      "character"
                                : "a backslash followed by spaces must end the line in a "
                                  "multi-line string (got " +
                                      code_point_text(text, k) + ")");
        advance_to(k > i + 1 ? k : i + 2);
        continue;
      }
    }
    advance_to(i + 1);
  }
  return std::nullopt;
}

// ------------------------------------------------------------------------------ --set overrides

// Marks (or unmarks) a node and everything under it as produced by a --set.
inline void mark(Checker& c, const toml::node* n, const std::string* spec) {
  if (spec != nullptr)
    c.from_set[n] = *spec;
  else
    c.from_set.erase(n);
  if (const auto* t = n->as_table())
    for (auto&& [k, v] : *t) mark(c, &v, spec);
  if (const auto* a = n->as_array())
    for (const toml::node& v : *a) mark(c, &v, spec);
}

inline bool all_digits(std::string_view s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

[[noreturn]] inline void override_fail(const std::string& spec, const std::string& msg) {
  throw InputError("--set " + spec + ": " + msg);
}

// One part of a --set key path: a key, or an array index written [N].
struct PathPart {
  std::string key;
  bool bracket = false;  // written [N]
};

inline void apply_override(toml::table& root, const std::string& spec, Checker& c) {
  const std::size_t eq = spec.find('=');
  if (eq == std::string::npos) override_fail(spec, "expected key.path=value");
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  const std::string path = trim(spec.substr(0, eq)), raw = trim(spec.substr(eq + 1));

  std::vector<PathPart> steps;
  for (std::size_t i = 0; i <= path.size();) {
    std::size_t j = i;
    while (j < path.size() && is_bare_key_char(path[j])) ++j;
    if (j == i)
      override_fail(
          spec, "bad key path " + in_quotes(path) + " (expected keys such as bodies[0].thickness)");
    steps.push_back({path.substr(i, j - i), false});
    while (j < path.size() && path[j] == '[') {
      const std::size_t close = path.find(']', j);
      if (close == std::string::npos ||
          !all_digits(std::string_view(path).substr(j + 1, close - j - 1)))
        override_fail(spec,
                      "bad array index in " + in_quotes(path) + " (expected [N] with N >= 0)");
      steps.push_back({path.substr(j + 1, close - j - 1), true});
      j = close + 1;
    }
    if (j == path.size()) break;
    if (path[j] != '.')
      override_fail(spec, "bad key path " + in_quotes(path) + " (unexpected " +
                              in_quotes(path.substr(j, 1)) + ")");
    i = j + 1;
  }

  // The value in TOML syntax; anything that is not one (a bare word, "5 cm") is a string.
  toml::table parsed;
  toml::node* value = nullptr;
  const std::string assignment = "v = " + raw;
  if (!find_toml_text_problem(assignment)) {
    try {
      parsed = toml::parse(std::string_view(assignment), std::string_view("--set"));
      if (parsed.size() == 1) value = parsed.get("v");
    } catch (const toml::parse_error&) {
    }
  }
  if (value == nullptr) {
    parsed = toml::table{};
    parsed.insert_or_assign("v", raw);
    value = parsed.get("v");
  }

  toml::node* cur = &root;
  std::string walked;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const PathPart& st = steps[k];
    const bool last = k + 1 == steps.size();
    toml::node* next = nullptr;
    if (toml::table* t = cur->as_table()) {
      if (st.bracket) override_fail(spec, in_quotes(walked) + " is a table, not an array");
      if (last) {
        if (toml::node* old = t->get(st.key)) mark(c, old, nullptr);
        t->insert_or_assign(st.key, std::move(*value));
      } else if (t->get(st.key) == nullptr) {
        if (steps[k + 1].bracket || all_digits(steps[k + 1].key))
          override_fail(spec, in_quotes(walked.empty() ? st.key : walked + "." + st.key) +
                                  " does not exist, so it has no entries to index");
        t->insert_or_assign(st.key, toml::table{});
        c.from_set[t->get(st.key)] = spec;
      }
      next = t->get(st.key);
      walked = walked.empty() ? st.key : walked + "." + st.key;
    } else if (toml::array* a = cur->as_array()) {
      if (!st.bracket && !all_digits(st.key))
        override_fail(spec,
                      in_quotes(walked) + " is an array; address its entries as " + walked + "[N]");
      std::size_t idx = 0;
      const auto r = std::from_chars(st.key.data(), st.key.data() + st.key.size(), idx);
      if (r.ec != std::errc() || idx >= a->size())
        override_fail(spec, "index " + st.key + " out of range (" + walked + " has " +
                                std::to_string(a->size()) +
                                (a->size() == 1 ? " entry)" : " entries)"));
      if (last) {
        mark(c, a->get(idx), nullptr);
        a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(idx), std::move(*value));
      }
      next = a->get(idx);
      walked += "[" + st.key + "]";
    } else {
      override_fail(spec, in_quotes(walked) + " is a " + describe(*cur) + ", not a table");
    }
    cur = next;
  }
  mark(c, cur, &spec);
}

}  // namespace iw::scene_toml

namespace iw {
struct Scene;
namespace scene_toml {
// scene_loader_dem.cpp: [gravity] and [dem], read after the FE bodies (fills Scene::dem and
// Scene::gravity); then, after [analysis], the DEM checks that need the analysis.
void read_dem(const TomlTable& root, Scene& s);
void check_dem_against_analysis(const TomlTable& root, const Scene& s);
void read_coupling(const TomlTable& root, Scene& s);
void read_design(const TomlTable& root, Scene& s);
}  // namespace scene_toml
}  // namespace iw

// The keys of a scene table declared once: TOML key, unit, accepted range or choices, default,
// the member of the scene structure it fills, and what it means. The loader reads a table's
// keys from its field list, the writer writes them, the diff compares them, and
// docs/scene-format.md's table of the section is generated from it (a test compares the two).
// Tables whose keys depend on each other in ways a list cannot say (geometry variants, the
// stiffness rules, sources) keep their own reading code; their simple keys join the lists as
// the loader moves over.
#pragma once

#include "core/scene/scene.h"

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

namespace iw {

/// The values a number key accepts: [lo, hi], either end open.
struct FieldRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
};
/// (0, hi] and [lo, hi].
constexpr FieldRange positive_up_to(double hi) { return {0.0, hi, true, false}; }
constexpr FieldRange between(double lo, double hi) { return {lo, hi, false, false}; }

/// One key of a scene table whose structure is `Spec`.
template <class Spec>
struct SceneField {
  /// The member it fills: a number, a number that may be left out (then unset: the code's
  /// default applies), or one of `choices`.
  using Member =
      std::variant<double Spec::*, std::optional<double> Spec::*, std::string Spec::*>;
  std::string_view key;
  /// The SI unit of the stored value ("" for a pure number); the loader accepts the unit words
  /// of that quantity (docs/scene-format.md, "Units").
  std::string_view unit;
  Member member;
  FieldRange range{};                           ///< numbers
  std::span<const std::string_view> choices{};  ///< text: the accepted values
  double default_number = 0.0;                  ///< numbers
  std::string_view default_text{};              ///< text: the default; optional numbers: what applies unset
  std::string_view default_note{};              ///< said after the default, e.g. "not checked"
  std::string_view help{};                      ///< what it means (docs, the wizard's tooltips)
};

/// The `[design]` table, in the order the loader reads, the writer writes and the docs list it.
std::span<const SceneField<DesignSpec>> design_fields();

}  // namespace iw

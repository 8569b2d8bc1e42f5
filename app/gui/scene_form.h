// The wizard's model: a base scene (the built-in template or a loaded file) plus one value per
// form field, each a `key.path=value` override exactly as `impactwall --set` takes it. Every
// change rebuilds the scene through iw::load_scene_text, so the form is checked by the scene
// loader itself and shows its messages; the last valid Scene is what the previews, the run and
// the saved file use.
#pragma once

#include "core/scene/scene.h"

#include <QObject>

#include <map>
#include <string>
#include <vector>

namespace iw::gui {

/// A typed field value as TOML: kept as is when it is a TOML number, quoted otherwise (so
/// "15 cm" becomes the unit string "15 cm" and a typo becomes a string the loader rejects).
std::string toml_value_text(const std::string& typed);
/// A number for display: the shortest text that reads back to the same double.
std::string display_number(double v);

/// The built-in scene a new design starts from (a generic wall; not the paper's values).
std::string default_scene_toml();

/// Why the wizard cannot edit `scene` (empty when it can): it edits coupled scenes with one
/// trapezoid wall, a rock material, a packed source (a count or a target fraction, a uniform
/// radius range or a grading curve), and a ground polyline. Element sizes are turned into element counts (see prepare_for_wizard).
std::string wizard_limits(const Scene& scene);
/// The scene as the wizard edits it: element_size replaced by the equivalent element count,
/// the design table enabled with its defaults when absent.
Scene prepare_for_wizard(Scene scene);

class SceneForm : public QObject {
  Q_OBJECT

 public:
  explicit SceneForm(QObject* parent = nullptr);

  /// Starts from `scene` (validated); fields are cleared and re-read by the pages.
  void set_base(const Scene& scene, const std::string& base_dir);
  const Scene& base() const { return base_; }
  const std::string& base_dir() const { return base_dir_; }

  /// Registers a field (its key path) as owned by wizard page `page`.
  void own(const std::string& key, int page);
  /// Sets a field's TOML value text and revalidates.
  void set_field(const std::string& key, const std::string& toml_value);
  /// Sets several fields and revalidates once.
  void set_fields(const std::vector<std::pair<std::string, std::string>>& values);
  std::vector<std::string> overrides() const;

  /// Switches the first rock source between a count and a target fraction (`volume`) and
  /// between a uniform radius range and a grading curve (`grading`). Overrides cannot remove a
  /// key, so the base scene changes: the key given up leaves the base and its field, the new
  /// one enters the base with a value taken from the current scene (`count_hint` for a count,
  /// e.g. what the packer produced; a grading through the radius range, and back). Keeps the
  /// other fields; revalidates.
  void set_source_kind(bool volume, bool grading, int count_hint);
  /// The kind the base has (what the page shows even while the form is invalid).
  bool source_volume() const { return base_.dem.sources[0].count <= 0; }
  bool source_grading() const { return !base_.dem.sources[0].grading_radius.empty(); }

  /// Switches between an accuracy preset (`preset`, core/sim/accuracy.h) and the per-key step
  /// (empty `preset`: analysis.transient.dt = `custom_dt`, dem.safety = `custom_safety`). Like
  /// set_source_kind the base changes, since a preset and the keys it sets exclude each other;
  /// the step fields leave. Revalidates.
  void set_accuracy(const std::string& preset, double custom_dt, double custom_safety);

  bool valid() const { return valid_; }
  /// The last valid scene (the base until a field changes).
  const Scene& scene() const { return scene_; }
  /// The loader's message without its location prefix, and the key path it names.
  const std::string& error() const { return error_; }
  const std::string& error_key() const { return error_key_; }
  /// The page that owns the key of the current error (-1: none, or valid).
  int error_page() const;
  /// Whether the current error stops page `page` (its own keys, an earlier page's or no page's).
  bool blocks(int page) const;
  /// Whether `key` (a field key) is the one the current error names.
  bool error_on(const std::string& key) const;

  /// The current scene as TOML (write_scene_toml of scene()); empty while invalid.
  std::string toml() const;
  /// Whether the scene differs from the one last saved or loaded.
  bool modified() const;
  void mark_saved();

 signals:
  void validated();
  /// A new base scene: the pages re-read their fields from scene().
  void base_changed();

 private:
  void validate();

  Scene base_, scene_, saved_;
  std::string base_text_, base_dir_ = ".";
  std::map<std::string, std::string> fields_;
  std::map<std::string, int> owner_;
  bool valid_ = true;
  std::string error_, error_key_;
};

}  // namespace iw::gui

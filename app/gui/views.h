// Drawing widgets of the wizard, painted with QPainter: the scene in world coordinates (ground,
// source zone, wall outline or mesh coloured by a nodal field, rocks) and a line plot of time
// series.
#pragma once

#include "core/fem/mesh.h"
#include "core/scene/scene.h"

#include <QString>
#include <QWidget>

#include <array>
#include <optional>
#include <vector>

namespace iw::gui {

/// Rocks to draw: centres and radii [m].
struct DiscCloud {
  std::vector<double> x, y, radius;
};

/// Colour of a value on the blue-green-yellow-red scale, t in [0, 1].
QColor field_colour(double t);

class SceneView : public QWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);

  /// Ground polylines, source polygons and the wall outline of `scene`.
  void set_scene(const Scene& scene);
  /// The wall's mesh (drawn instead of the outline); an empty mesh clears it.
  void set_mesh(const FeMesh& mesh);
  /// A nodal field on the mesh (e.g. von Mises [Pa]); empty clears it. `label` names it.
  void set_field(const Eigen::VectorXd& nodal, const QString& label, double max_value = 0.0);
  void set_discs(const DiscCloud& discs);
  /// Highlights the ground polyline (0), the source polygon (1) or nothing (-1).
  void set_highlight(int what);
  /// A line of text drawn in the top left corner.
  void set_caption(const QString& caption);
  /// Shows only this box [xmin, ymin, xmax, ymax] (a close-up); empty: everything.
  void set_view_box(const std::optional<std::array<double, 4>>& box);

  QSize sizeHint() const override { return {520, 320}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  std::vector<std::vector<Eigen::Vector2d>> grounds_, sources_;
  std::vector<Eigen::Vector2d> wall_;
  std::optional<std::pair<double, double>> zone_;   ///< accumulation zone x range
  FeMesh mesh_;
  Eigen::VectorXd field_;
  QString field_label_, caption_;
  double field_max_ = 0.0;
  DiscCloud discs_;
  int highlight_ = -1;
  std::optional<std::array<double, 4>> box_;
};

/// The wall's bounding box grown by `margin` on each side (for a close-up).
std::optional<std::array<double, 4>> wall_box(const FeMesh& mesh, double margin);

/// Time series on one pair of axes, each with its name in the legend.
class PlotWidget : public QWidget {
  Q_OBJECT

 public:
  explicit PlotWidget(QWidget* parent = nullptr);
  void clear();
  void add_series(const QString& name, const std::vector<double>& x, const std::vector<double>& y);
  void set_labels(const QString& x, const QString& y);
  /// A vertical marker at x (e.g. the snapshot time shown); NaN hides it.
  void set_marker(double x);
  int series_count() const { return static_cast<int>(series_.size()); }

  QSize sizeHint() const override { return {520, 240}; }

 protected:
  void paintEvent(QPaintEvent*) override;

 private:
  struct Series {
    QString name;
    std::vector<double> x, y;
  };
  std::vector<Series> series_;
  QString x_label_, y_label_;
  double marker_;
};

}  // namespace iw::gui

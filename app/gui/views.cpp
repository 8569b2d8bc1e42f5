// Drawing widgets (see views.h).
#include "app/gui/views.h"

#include <QPainter>
#include <QPainterPath>

#include <algorithm>
#include <cmath>
#include <limits>

namespace iw::gui {

QColor field_colour(double t) {
  t = std::clamp(t, 0.0, 1.0);
  // blue -> cyan -> green -> yellow -> red
  const double stops[5][3] = {{0.15, 0.25, 0.85}, {0.1, 0.7, 0.9}, {0.2, 0.75, 0.3},
                              {0.95, 0.85, 0.15}, {0.85, 0.15, 0.1}};
  const double s = t * 4.0;
  const int i = std::min(3, static_cast<int>(s));
  const double f = s - i;
  auto mix = [&](int c) { return stops[i][c] + f * (stops[i + 1][c] - stops[i][c]); };
  return QColor::fromRgbF(static_cast<float>(mix(0)), static_cast<float>(mix(1)),
                          static_cast<float>(mix(2)));
}

namespace {

std::vector<Eigen::Vector2d> wall_outline(const GeometrySpec& g) {
  const double x0 = g.origin.x(), y0 = g.origin.y();
  if (g.type == GeometryType::rectangle)
    return {{x0, y0}, {x0 + g.width, y0}, {x0 + g.width, y0 + g.height}, {x0, y0 + g.height}};
  if (g.type != GeometryType::trapezoid) return {};
  double top_left = x0 + g.base_width - g.top_width;   // vertical back face
  if (g.vertical == VerticalFace::impact) top_left = x0;
  if (g.vertical == VerticalFace::none) top_left = x0 + 0.5 * (g.base_width - g.top_width);
  return {{x0, y0},
          {x0 + g.base_width, y0},
          {top_left + g.top_width, y0 + g.height},
          {top_left, y0 + g.height}};
}

/// World-to-widget mapping that keeps the aspect ratio, y up.
struct Frame {
  double xmin = 0, ymin = 0, scale = 1, ox = 0, oy = 0;
  QPointF map(double x, double y) const { return {ox + (x - xmin) * scale, oy - (y - ymin) * scale}; }
  QPointF map(const Eigen::Vector2d& p) const { return map(p.x(), p.y()); }
};

using Polylines = std::vector<std::vector<Eigen::Vector2d>>;

/// The box [xmin, xmax] x [ymin, ymax] of what is drawn.
struct Bounds {
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  void grow(double x, double y) {
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
};

/// The box of the ground, the source zones, the wall (outline and mesh) and the rocks; not
/// finite when there is nothing.
Bounds drawn_bounds(const Polylines& grounds, const Polylines& sources,
                    const std::vector<Eigen::Vector2d>& wall, const FeMesh& mesh,
                    const DiscCloud& discs) {
  Bounds b;
  for (const auto& l : grounds)
    for (const auto& q : l) b.grow(q.x(), q.y());
  for (const auto& l : sources)
    for (const auto& q : l) b.grow(q.x(), q.y());
  for (const auto& q : wall) b.grow(q.x(), q.y());
  for (int i = 0; i < mesh.n_nodes(); ++i) b.grow(mesh.nodes(i, 0), mesh.nodes(i, 1));
  for (std::size_t i = 0; i < discs.x.size(); ++i) b.grow(discs.x[i], discs.y[i]);
  return b;
}

/// The ground polylines; the first one highlighted (thicker, its points numbered) when
/// `highlight`.
void draw_ground(QPainter& p, const Frame& f, const Polylines& grounds, bool highlight) {
  for (std::size_t k = 0; k < grounds.size(); ++k) {
    const auto& l = grounds[k];
    QPainterPath path;
    for (std::size_t i = 0; i < l.size(); ++i)
      i == 0 ? path.moveTo(f.map(l[i])) : path.lineTo(f.map(l[i]));
    p.setPen(QPen(highlight && k == 0 ? QColor(200, 80, 0) : QColor(90, 70, 50),
                  highlight && k == 0 ? 3.0 : 2.0));
    p.drawPath(path);
    if (highlight && k == 0) {
      p.setBrush(QColor(200, 80, 0));
      for (std::size_t i = 0; i < l.size(); ++i) {
        p.drawEllipse(f.map(l[i]), 4, 4);
        p.drawText(f.map(l[i]) + QPointF(6, -6), QString::number(i + 1));
      }
      p.setBrush(Qt::NoBrush);
    }
  }
}

/// The source zones, dashed; the first one highlighted when `highlight`.
void draw_sources(QPainter& p, const Frame& f, const Polylines& sources, bool highlight) {
  for (std::size_t k = 0; k < sources.size(); ++k) {
    QPolygonF poly;
    for (const auto& q : sources[k]) poly << f.map(q);
    const bool hl = highlight && k == 0;
    p.setPen(QPen(hl ? QColor(200, 80, 0) : QColor(120, 120, 120), hl ? 2.0 : 1.2, Qt::DashLine));
    p.setBrush(QColor(160, 160, 160, 30));
    p.drawPolygon(poly);
    p.setBrush(Qt::NoBrush);
  }
}

/// The wall: the mesh (coloured by the nodal field over fmax when given) or the outline.
void draw_wall(QPainter& p, const Frame& f, const FeMesh& mesh,
               const std::vector<Eigen::Vector2d>& wall, const Eigen::VectorXd& field,
               double fmax) {
  if (mesh.n_elements() > 0) {
    for (int e = 0; e < mesh.n_elements(); ++e) {
      QPolygonF tri;
      double mean = 0.0;
      for (int c = 0; c < 3; ++c) {
        const int n = mesh.elements(e, c);
        tri << f.map(mesh.nodes(n, 0), mesh.nodes(n, 1));
        if (field.size() > 0) mean += field(n) / 3.0;
      }
      p.setBrush(field.size() > 0 ? field_colour(mean / fmax) : QColor(205, 205, 200));
      p.setPen(QPen(QColor(60, 60, 60), 0.5));
      p.drawPolygon(tri);
    }
    p.setBrush(Qt::NoBrush);
  } else if (!wall.empty()) {
    QPolygonF poly;
    for (const auto& q : wall) poly << f.map(q);
    p.setPen(QPen(QColor(60, 60, 60), 1.5));
    p.setBrush(QColor(205, 205, 200));
    p.drawPolygon(poly);
    p.setBrush(Qt::NoBrush);
  }
}

/// The rocks, as discs of their radius.
void draw_rocks(QPainter& p, const Frame& f, const DiscCloud& discs) {
  p.setPen(QPen(QColor(70, 50, 40), 0.8));
  p.setBrush(QColor(170, 120, 90, 200));
  for (std::size_t i = 0; i < discs.x.size(); ++i) {
    const double r = discs.radius[i] * f.scale;
    p.drawEllipse(f.map(discs.x[i], discs.y[i]), r, r);
  }
  p.setBrush(Qt::NoBrush);
}

/// The field's colour bar at x0 (from y = 24, bh high), 0 to fmax in MPa.
void draw_colour_bar(QPainter& p, double x0, double bh, const QString& label, double fmax) {
  const double y0 = 24.0;
  for (int i = 0; i < 64; ++i) {
    const double t = 1.0 - i / 63.0;
    p.fillRect(QRectF(x0, y0 + bh * i / 64.0, 14.0, bh / 64.0 + 1.0), field_colour(t));
  }
  p.setPen(Qt::black);
  p.drawText(QPointF(x0 - 4, y0 - 8), label);
  p.drawText(QPointF(x0 + 18, y0 + 10), QString::number(fmax / 1e6, 'g', 3));
  p.drawText(QPointF(x0 + 18, y0 + bh), QStringLiteral("0"));
  p.drawText(QPointF(x0 + 18, y0 + bh / 2), QStringLiteral("MPa"));
}

/// The scale bar in the bottom left corner (at y): a round length about a fifth of `span`.
void draw_scale_bar(QPainter& p, const Frame& f, double span, double y) {
  const double target = 0.2 * span;
  const double pow10 = std::pow(10.0, std::floor(std::log10(target)));
  double len = pow10;
  for (double m : {2.0, 5.0, 10.0})
    if (m * pow10 <= target) len = m * pow10;
  const QPointF a(12.0, y), b(12.0 + len * f.scale, y);
  p.setPen(QPen(Qt::black, 1.5));
  p.drawLine(a, b);
  p.drawText(a + QPointF(0, -4), QString::number(len, 'g', 3) + QStringLiteral(" m"));
}

}  // namespace


SceneView::SceneView(QWidget* parent) : QWidget(parent) {
  setMinimumSize(320, 200);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void SceneView::set_scene(const Scene& scene) {
  grounds_.clear();
  sources_.clear();
  zone_.reset();
  for (const BoundarySpec& b : scene.dem.boundaries) {
    grounds_.push_back(b.points);
    if (b.closed && !b.points.empty()) grounds_.back().push_back(b.points.front());
  }
  for (const RockSourceSpec& s : scene.dem.sources) sources_.push_back(s.polygon);
  wall_ = scene.bodies.empty() ? std::vector<Eigen::Vector2d>{} : wall_outline(scene.bodies[0].geometry);
  // Accumulation zone: from the slope's toe (the first ground point after the last one above
  // the ground level at the wall) to the wall's impact face.
  if (!wall_.empty() && !scene.dem.boundaries.empty()) {
    const auto& pts = scene.dem.boundaries[0].points;
    const double xw = wall_[0].x(), yw = wall_[0].y();
    std::optional<double> toe;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i)
      if (pts[i].x() < xw && pts[i].y() > yw + 1e-9 && pts[i + 1].x() <= xw) toe = pts[i + 1].x();
    if (toe && *toe < xw) zone_ = std::make_pair(*toe, xw);
  }
  update();
}

void SceneView::set_mesh(const FeMesh& mesh) {
  mesh_ = mesh;
  if (field_.size() != mesh_.n_nodes()) field_.resize(0);
  update();
}

void SceneView::set_field(const Eigen::VectorXd& nodal, const QString& label, double max_value) {
  field_ = nodal;
  field_label_ = label;
  field_max_ = max_value;
  update();
}

void SceneView::set_discs(const DiscCloud& discs) {
  discs_ = discs;
  update();
}

void SceneView::set_highlight(int what) {
  highlight_ = what;
  update();
}

void SceneView::set_caption(const QString& caption) {
  caption_ = caption;
  update();
}

void SceneView::set_view_box(const std::optional<std::array<double, 4>>& box) {
  box_ = box;
  update();
}

std::optional<std::array<double, 4>> wall_box(const FeMesh& mesh, double margin) {
  if (mesh.n_nodes() == 0) return std::nullopt;
  return std::array<double, 4>{mesh.nodes.col(0).minCoeff() - margin, mesh.nodes.col(1).minCoeff() - margin,
                               mesh.nodes.col(0).maxCoeff() + margin, mesh.nodes.col(1).maxCoeff() + margin};
}

void SceneView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), QColor(250, 250, 247));

  const Bounds b = drawn_bounds(grounds_, sources_, wall_, mesh_, discs_);
  double xmin = b.xmin, xmax = b.xmax, ymin = b.ymin, ymax = b.ymax;
  if (!std::isfinite(xmin)) {
    p.setPen(Qt::gray);
    p.drawText(rect(), Qt::AlignCenter, tr("nothing to draw yet"));
    return;
  }
  if (box_) {
    xmin = (*box_)[0];
    ymin = (*box_)[1];
    xmax = (*box_)[2];
    ymax = (*box_)[3];
  } else {
    const double margin = 0.05 * std::max(xmax - xmin, ymax - ymin) + 1e-6;
    xmin -= margin;
    xmax += margin;
    ymin -= margin;
    ymax += margin;
  }
  const double legend = field_.size() > 0 ? 70.0 : 0.0;
  const double w = width() - 16.0 - legend, h = height() - 16.0;
  Frame f;
  f.xmin = xmin;
  f.ymin = ymin;
  f.scale = std::min(w / (xmax - xmin), h / (ymax - ymin));
  f.ox = 8.0 + 0.5 * (w - f.scale * (xmax - xmin));
  f.oy = 8.0 + 0.5 * (h + f.scale * (ymax - ymin));
  if (box_) p.setClipRect(QRectF(8.0, 8.0, w, h));

  // Accumulation zone.
  if (zone_) {
    const QPointF a = f.map(zone_->first, ymin), c = f.map(zone_->second, ymax);
    p.fillRect(QRectF(a, c).normalized(), QColor(255, 236, 179, 110));
  }
  draw_ground(p, f, grounds_, highlight_ == 0);
  draw_sources(p, f, sources_, highlight_ == 1);
  double fmax = field_max_;
  if (field_.size() > 0 && fmax <= 0.0) fmax = std::max(field_.maxCoeff(), 1e-300);
  draw_wall(p, f, mesh_, wall_, field_, fmax);
  draw_rocks(p, f, discs_);
  p.setClipping(false);
  if (field_.size() > 0)
    draw_colour_bar(p, width() - legend + 8.0, height() - 60.0, field_label_, fmax);
  draw_scale_bar(p, f, xmax - xmin, height() - 12.0);
  if (!caption_.isEmpty()) {
    p.setPen(Qt::black);
    p.drawText(QRectF(10, 6, width() - 20, 20), Qt::AlignLeft | Qt::AlignTop, caption_);
  }
}

// ------------------------------------------------------------------------------------ plots

PlotWidget::PlotWidget(QWidget* parent)
    : QWidget(parent), marker_(std::numeric_limits<double>::quiet_NaN()) {
  setMinimumSize(320, 180);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void PlotWidget::clear() {
  series_.clear();
  update();
}

void PlotWidget::add_series(const QString& name, const std::vector<double>& x,
                            const std::vector<double>& y) {
  series_.push_back({name, x, y});
  update();
}

void PlotWidget::set_labels(const QString& x, const QString& y) {
  x_label_ = x;
  y_label_ = y;
  update();
}

void PlotWidget::set_marker(double x) {
  marker_ = x;
  update();
}

void PlotWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), Qt::white);
  const QRectF area(60, 12, width() - 76, height() - 48);
  p.setPen(QColor(80, 80, 80));
  p.drawRect(area);
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = 0.0, ymax = -xmin;
  for (const Series& s : series_)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      ymin = std::min(ymin, s.y[i]);
      ymax = std::max(ymax, s.y[i]);
    }
  if (!std::isfinite(xmin) || xmax <= xmin) {
    p.drawText(area, Qt::AlignCenter, tr("no data"));
    return;
  }
  if (ymax <= ymin) ymax = ymin + 1.0;
  auto map = [&](double x, double y) {
    return QPointF(area.left() + (x - xmin) / (xmax - xmin) * area.width(),
                   area.bottom() - (y - ymin) / (ymax - ymin) * area.height());
  };
  // Ticks: five on each axis.
  for (int k = 0; k <= 4; ++k) {
    const double xv = xmin + k * (xmax - xmin) / 4.0, yv = ymin + k * (ymax - ymin) / 4.0;
    const QPointF px = map(xv, ymin), py = map(xmin, yv);
    p.setPen(QColor(225, 225, 225));
    p.drawLine(QPointF(px.x(), area.top()), QPointF(px.x(), area.bottom()));
    p.drawLine(QPointF(area.left(), py.y()), QPointF(area.right(), py.y()));
    p.setPen(Qt::black);
    p.drawText(QRectF(px.x() - 30, area.bottom() + 2, 60, 16), Qt::AlignHCenter,
               QString::number(xv, 'g', 3));
    p.drawText(QRectF(0, py.y() - 8, 56, 16), Qt::AlignRight | Qt::AlignVCenter,
               QString::number(yv, 'g', 3));
  }
  p.drawText(QRectF(area.left(), height() - 16, area.width(), 16), Qt::AlignHCenter, x_label_);
  p.save();
  p.translate(10, area.center().y());
  p.rotate(-90);
  p.drawText(QRectF(-area.height() / 2, -8, area.height(), 16), Qt::AlignHCenter, y_label_);
  p.restore();
  const QColor colours[] = {QColor(31, 119, 180), QColor(214, 39, 40), QColor(44, 160, 44),
                            QColor(148, 103, 189), QColor(255, 127, 14), QColor(23, 190, 207)};
  for (std::size_t k = 0; k < series_.size(); ++k) {
    const Series& s = series_[k];
    QPainterPath path;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      i == 0 ? path.moveTo(map(s.x[i], s.y[i])) : path.lineTo(map(s.x[i], s.y[i]));
    const QColor c = colours[k % 6];
    p.setPen(QPen(c, 1.4));
    p.drawPath(path);
    p.drawText(QPointF(area.right() - 150, area.top() + 16 + 15 * static_cast<double>(k)), s.name);
  }
  if (std::isfinite(marker_) && marker_ >= xmin && marker_ <= xmax) {
    p.setPen(QPen(QColor(0, 0, 0, 140), 1.0, Qt::DashLine));
    p.drawLine(map(marker_, ymin), map(marker_, ymax));
  }
}

}  // namespace iw::gui

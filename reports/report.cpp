// The design report (see report.h): pages painted with QPainter on a QPdfWriter.
#include "reports/report.h"
#include "reports/qt_paint.h"

#include <QColor>
#include <QFont>
#include <QGuiApplication>
#include <QPainter>
#include <QPainterPath>
#include <QPdfWriter>
#include <QPen>
#include <QPolygonF>
#include <QString>

#include "core/sim/accuracy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

namespace iw {
namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

std::string num(double v, int digits = 4) {
  if (!std::isfinite(v)) return "inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// The preset the run used, the DT it gave and the figures measured for it on the paper's
// scenes (core/sim/accuracy.h); "custom" with the DT for a scene that gives its own step.
// How the wall stands: fixed supports, or a frictional base (docs/design.md).
std::string base_statement(const Scene& scene) {
  for (const SupportSpec& s : scene.supports)
    if (s.frictional)
      return "on a frictional base ('" + s.set + "'): mu = " + num(s.friction, 3) +
             ", k_v = " + num(s.subgrade_modulus / 1e6, 4) + " MN/m3, k_h = " +
             num((s.shear_subgrade_modulus > 0.0 ? s.shear_subgrade_modulus : s.subgrade_modulus) /
                     1e6,
                 4) +
             " MN/m3, base damping " + num(s.base_damping_ratio, 3) +
             "; it may slide, rock and lift off in the run";
  std::string sets;
  for (const SupportSpec& s : scene.supports) sets += (sets.empty() ? "'" : ", '") + s.set + "'";
  return sets.empty() ? "no supports" : "fixed at " + sets + " (its reactions are the base's)";
}

std::string accuracy_statement(const Scene& scene, const CoupledRunResult& run) {
  const double factor = run.staggered_limit > 0.0 ? run.fe_dt / run.staggered_limit : 0.0;
  const std::string dt = "DT = " + num(run.fe_dt, 4) + " s = " + num(factor, 3) +
                         " x the staggered contact limit " + num(run.staggered_limit, 4) + " s";
  const AccuracyPreset* p = find_accuracy_preset(scene.accuracy);
  if (p == nullptr) return "custom (analysis.transient.dt given): " + dt;
  auto pct = [](double v) { return num(100.0 * v, 2) + " %"; };
  return "preset " + std::string(p->name) + ": " + dt + ", dem.safety " + num(p->dem_safety, 3) +
         ". Measured for this preset on the paper's wall over its first 1.2 s: coupled ledger "
         "error " + pct(p->impact_wall.ledger_error) + ", peaks within " +
         pct(p->impact_wall.peak_change) + " of the fine preset (the rock paths are chaotic: "
         "that spread is not a discretization error), cost " + num(p->impact_wall.cost_ratio, 2) +
         " x fine; on the paper's beam: ledger " + pct(p->beam_impact.ledger_error) + ", peaks " +
         pct(p->beam_impact.peak_change) + " from fine, cost " +
         num(p->beam_impact.cost_ratio, 2) + " x fine (docs/accuracy.md)";
}

// Colour of a value in [0, 1]: blue - green - yellow - red.
QColor ramp(double f) {
  f = std::clamp(f, 0.0, 1.0);
  const double r = std::clamp(1.5 - std::abs(4.0 * f - 3.0), 0.0, 1.0);
  const double g = std::clamp(1.5 - std::abs(4.0 * f - 2.0), 0.0, 1.0);
  const double b = std::clamp(1.5 - std::abs(4.0 * f - 1.0), 0.0, 1.0);
  return QColor::fromRgbF(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b));
}

struct Series {
  std::string name;
  const std::vector<double>* t;
  std::vector<double> y;   // already scaled to the plot's unit
  QColor colour;
};

class Document {
 public:
  explicit Document(const std::string& path) : writer_(q(path)) {
    writer_.setPageSize(QPageSize(QPageSize::A4));
    writer_.setResolution(150);
    writer_.setPageMargins(QMarginsF(15, 15, 15, 15), QPageLayout::Millimeter);
    writer_.setTitle("impactwall design report");
    writer_.setCreator("impactwall");
    if (!painter_.begin(&writer_)) throw std::runtime_error(path + ": cannot write the PDF");
    width_ = writer_.width();
    height_ = writer_.height();
  }
  ~Document() {
    if (painter_.isActive()) painter_.end();
  }
  QPainter& p() { return painter_; }
  double width() const { return width_; }
  double y() const { return y_; }
  void skip(double dy) { y_ += dy; }
  void new_page() {
    writer_.newPage();
    y_ = 0.0;
  }
  void need(double dy) {
    if (y_ + dy > height_) new_page();
  }
  void heading(const std::string& text) {
    need(80);
    QFont f("DejaVu Sans", 15, QFont::Bold);
    painter_.setFont(f);
    painter_.setPen(Qt::black);
    y_ += 20;
    painter_.drawText(QRectF(0, y_, width_, 40), Qt::AlignLeft | Qt::AlignVCenter, q(text));
    y_ += 48;
  }
  void line(const std::string& text, bool bold = false, double size = 9.5) {
    QFont f("DejaVu Sans", static_cast<int>(size), bold ? QFont::Bold : QFont::Normal);
    painter_.setFont(f);
    painter_.setPen(Qt::black);
    const QRectF box(0, y_, width_, 1000);
    const QRectF used = painter_.boundingRect(box, Qt::TextWordWrap | Qt::AlignLeft, q(text));
    need(used.height() + 4);
    painter_.drawText(QRectF(0, y_, width_, used.height() + 2), Qt::TextWordWrap | Qt::AlignLeft,
                      q(text));
    y_ += used.height() + 4;
  }
  /// A table: column widths as fractions of the page width.
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
             const std::vector<double>& widths, double size = 8.0) {
    QFont f("DejaVu Sans", static_cast<int>(size));
    QFont fb("DejaVu Sans", static_cast<int>(size), QFont::Bold);
    auto draw_row = [&](const std::vector<std::string>& cells, bool bold) {
      painter_.setFont(bold ? fb : f);
      double h = 0.0;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const QRectF box(0, 0, widths[c] * width_ - 6, 1000);
        h = std::max(h, painter_.boundingRect(box, Qt::TextWordWrap, q(cells[c])).height());
      }
      need(h + 6);
      double x = 0.0;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        painter_.drawText(QRectF(x, y_, widths[c] * width_ - 6, h + 2), Qt::TextWordWrap,
                          q(cells[c]));
        x += widths[c] * width_;
      }
      y_ += h + 6;
      painter_.setPen(QPen(QColor(190, 190, 190), 1));
      painter_.drawLine(QPointF(0, y_ - 3), QPointF(width_, y_ - 3));
      painter_.setPen(Qt::black);
    };
    draw_row(header, true);
    for (const auto& r : rows) draw_row(r, false);
    y_ += 8;
  }
  /// A time-history plot of several series in one frame.
  void plot(const std::string& title, const std::string& unit, const std::vector<Series>& series,
            double height = 330) {
    need(height + 40);
    const QRectF frame(70, y_ + 26, width_ - 90, height - 60);
    painter_.setFont(QFont("DejaVu Sans", 9, QFont::Bold));
    painter_.setPen(Qt::black);
    painter_.drawText(QRectF(0, y_, width_, 24), Qt::AlignLeft, q(title));
    double t0 = std::numeric_limits<double>::infinity(), t1 = -t0, y0 = t0, y1 = -t0;
    for (const auto& s : series)
      for (std::size_t k = 0; k < s.y.size() && k < s.t->size(); ++k) {
        t0 = std::min(t0, (*s.t)[k]);
        t1 = std::max(t1, (*s.t)[k]);
        y0 = std::min(y0, s.y[k]);
        y1 = std::max(y1, s.y[k]);
      }
    if (!(t1 > t0)) t1 = t0 + 1.0;
    if (!(y1 > y0)) {
      y0 -= 1.0;
      y1 += 1.0;
    }
    painter_.setPen(QPen(Qt::black, 1));
    painter_.drawRect(frame);
    painter_.setFont(QFont("DejaVu Sans", 7));
    auto label_y = [&](double v, double at) {
      painter_.drawText(QRectF(0, at - 10, 66, 20), Qt::AlignRight | Qt::AlignVCenter, q(num(v, 3)));
    };
    label_y(y1, frame.top());
    label_y(y0, frame.bottom());
    label_y(0.5 * (y0 + y1), frame.center().y());
    painter_.drawText(QRectF(frame.left(), frame.bottom() + 2, 200, 18), Qt::AlignLeft,
                      q(num(t0, 3) + " s"));
    painter_.drawText(QRectF(frame.right() - 200, frame.bottom() + 2, 200, 18), Qt::AlignRight,
                      q(num(t1, 3) + " s"));
    painter_.drawText(QRectF(frame.left(), frame.bottom() + 2, frame.width(), 18), Qt::AlignHCenter,
                      q("time [s]; values in " + unit));
    double legend_x = frame.left() + 8;
    for (const auto& s : series) {
      QPainterPath path;
      const std::size_t n = std::min(s.y.size(), s.t->size());
      // At most ~2000 points per curve: keep the extremes of each bucket.
      const std::size_t bucket = std::max<std::size_t>(1, n / 1000);
      bool first = true;
      for (std::size_t k = 0; k < n; k += bucket) {
        std::size_t lo = k, hi = k;
        for (std::size_t j = k; j < std::min(n, k + bucket); ++j) {
          if (s.y[j] < s.y[lo]) lo = j;
          if (s.y[j] > s.y[hi]) hi = j;
        }
        for (std::size_t j : {std::min(lo, hi), std::max(lo, hi)}) {
          const QPointF pt(frame.left() + ((*s.t)[j] - t0) / (t1 - t0) * frame.width(),
                           frame.bottom() - (s.y[j] - y0) / (y1 - y0) * frame.height());
          if (first) path.moveTo(pt);
          else path.lineTo(pt);
          first = false;
        }
      }
      painter_.setPen(QPen(s.colour, 1.2));
      painter_.drawPath(path);
      painter_.drawLine(QPointF(legend_x, frame.top() + 12), QPointF(legend_x + 20, frame.top() + 12));
      painter_.setPen(Qt::black);
      painter_.drawText(QRectF(legend_x + 24, frame.top() + 3, 260, 18), Qt::AlignLeft, q(s.name));
      legend_x += 30 + 7.0 * static_cast<double>(s.name.size());
    }
    y_ += height;
  }

 private:
  QPdfWriter writer_;
  QPainter painter_;
  double width_ = 0.0, height_ = 0.0, y_ = 0.0;
};

/// The wall coloured by nodal von Mises (per triangle, the mean of its corners), with the rocks,
/// in `rect`, scaled to the scene's box; displacement magnified by `magnify`.
void draw_scene(QPainter& p, const QRectF& rect, const FeMesh& mesh, const CoupledSnapshot& s,
                double vm_max, double magnify, const std::array<double, 4>& box,
                const std::vector<BoundarySpec>& boundaries) {
  const double sx = rect.width() / (box[2] - box[0]), sy = rect.height() / (box[3] - box[1]);
  const double scale = std::min(sx, sy);
  auto map = [&](double x, double y) {
    return QPointF(rect.left() + (x - box[0]) * scale, rect.bottom() - (y - box[1]) * scale);
  };
  p.setPen(QPen(QColor(120, 120, 120), 0.5));
  p.drawRect(rect);
  p.save();
  p.setClipRect(rect);
  p.setPen(QPen(QColor(40, 40, 40), 1.2));
  for (const auto& b : boundaries) {
    QPolygonF line;
    for (const auto& pt : b.points) line << map(pt.x(), pt.y());
    if (b.closed) p.drawPolygon(line);
    else p.drawPolyline(line);
  }
  for (int e = 0; e < mesh.n_elements(); ++e) {
    QPolygonF tri;
    double vm = 0.0;
    for (int c = 0; c < 3; ++c) {
      const int n = mesh.elements(e, c);
      const double ux = s.displacement.size() ? magnify * s.displacement(2 * n) : 0.0;
      const double uy = s.displacement.size() ? magnify * s.displacement(2 * n + 1) : 0.0;
      tri << map(mesh.nodes(n, 0) + ux, mesh.nodes(n, 1) + uy);
      vm += s.von_mises.size() ? s.von_mises(n) / 3.0 : 0.0;
    }
    p.setBrush(ramp(vm_max > 0.0 ? vm / vm_max : 0.0));
    p.setPen(QPen(QColor(60, 60, 60), 0.3));
    p.drawPolygon(tri);
  }
  p.setBrush(QColor(150, 110, 80));
  p.setPen(QPen(QColor(70, 50, 30), 0.5));
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const QPointF c = map(s.x[i], s.y[i]);
    p.drawEllipse(c, s.radius[i] * scale, s.radius[i] * scale);
  }
  p.restore();
  p.setBrush(Qt::NoBrush);
  p.setPen(Qt::black);
  p.setFont(QFont("DejaVu Sans", 8));
  p.drawText(QRectF(rect.left() + 4, rect.top() + 2, rect.width(), 18), Qt::AlignLeft,
             q("t = " + num(s.t, 3) + " s"));
}

double principal_tension(double sxx, double syy, double sxy) {
  return 0.5 * (sxx + syy) + std::hypot(0.5 * (sxx - syy), sxy);
}
double principal_compression(double sxx, double syy, double sxy) {
  return std::hypot(0.5 * (sxx - syy), sxy) - 0.5 * (sxx + syy);
}

std::string mpa(double pa) { return num(pa / 1e6, 4) + " MPa"; }

/// A factor of safety as text: "no demand" for the 1e30 of a case without one.
std::string factor(double fs) { return fs >= 1e29 ? "no demand" : num(fs, 3); }

/// The stability checks' load cases and the rigid block's response (docs/design-checks.md).
void stability_section(Document& doc, const StabilityDetail& st,
                       const std::vector<standards::Check>& checks) {
  double need_sliding = 1.5, need_overturning = 2.0;   // the code's factors, as in its checks
  for (const auto& c : checks) {
    if (c.name == "sliding (static)") need_sliding = c.demand;
    if (c.name == "overturning (static)") need_overturning = c.demand;
  }
  doc.line("Stability: the wall as a rigid block on its foundation", true);
  const RigidBlock& b = st.block;
  doc.line("The fixed-base FE wall rings after each impact, so its base reactions are reported, "
           "not checked. The checks apply the rocks' recorded load to the wall as a rigid block "
           "(" + num(b.weight() / 1e3, 3) + " kN/m, base " + num(b.x_left, 4) + " to " +
           num(b.x_right, 4) + " m at y = " + num(b.y_base, 3) + " m, centroid (" +
           num(b.xc, 4) + ", " + num(b.yc, 4) + ") m), with the load taken on its reference "
           "position.");
  std::vector<std::vector<std::string>> rows;
  auto row = [&](const std::string& name, const ResultantLoad& l, const StaticStability& s) {
    const bool on_base = std::isfinite(s.eccentricity);
    rows.push_back({name, num(l.fx / 1e3, 3) + " / " + num(l.fy == 0.0 ? 0.0 : -l.fy / 1e3, 3),
                    num(s.resisting / 1e3, 3) + " / " + num(s.overturning / 1e3, 3),
                    factor(s.fs_overturning), factor(s.fs_sliding),
                    on_base ? num(s.eccentricity, 3) : "-",
                    std::isfinite(s.q_max) ? num(s.q_max / 1e3, 3) : "off the base"});
  };
  row("rocks at rest (end of the run)", st.rest_load, st.rest);
  if (st.design_case) row("design volume (Rankine fill)", st.design_load, st.design);
  doc.table({"static case", "rocks' load H / V down [kN/m]", "M_R / M_O about the toe [kN m/m]",
             "FS overturning", "FS sliding", "e [m]", "q_max [kPa]"},
            rows, {0.22, 0.15, 0.17, 0.11, 0.09, 0.1, 0.16});
  doc.line("Rocks at rest: the rocks' load averaged over the last " + num(st.rest_window, 3) +
           " s of the run (its rows spread by " + num(st.rest_spread / 1e3, 3) +
           " kN/m in x). Beside it, Rankine's active thrust of a level fill as high as the pile "
           "at the wall's back (" + num(st.pile_height, 3) + " m, K_a = " + num(st.ka, 3) +
           " for phi = atan(mu) = " + num(st.friction_angle * 180.0 / 3.141592653589793, 3) +
           " deg, gamma = " + num(st.unit_weight / 1e3, 3) + " kN/m3): " +
           num(st.rankine_rest / 1e3, 3) + " kN/m.");
  if (st.design_case)
    doc.line("Design volume: " + num(st.design_bulk_volume, 3) + " m3/m as a level fill against "
             "the wall, " + num(st.design_height, 3) + " m high at it" +
             (st.design_overtops ? " (the fill would stand above the wall's top: capped there)"
                                 : "") +
             "; Rankine's thrust at a third of that height.");
  // What the static checks ask of the wall under the pile at rest (the governing thrust).
  {
    const StaticStability& s = st.rest;
    if (s.horizontal > 0.0) {
      const double mu = st.base_friction;
      std::string need = "Under the pile at rest, FS " + num(need_sliding, 3) +
                         " against sliding needs a base normal force of " +
                         num(need_sliding * s.horizontal / std::max(mu, 1e-12) / 1e3, 3) +
                         " kN/m (now " + num(s.normal / 1e3, 3) + ")";
      if (s.overturning > 0.0)
        need += ", and FS " + num(need_overturning, 3) +
                " against overturning a resisting moment of " +
                num(need_overturning * s.overturning / 1e3, 3) + " kN m/m about the toe (now " +
                num(s.resisting / 1e3, 3) + ")";
      doc.line(need + ": a heavier, wider section or an anchored base.");
    }
  }
  if (!st.impact_computed) {
    doc.line("Impacts: not computed (" + st.impact_note + ").");
    return;
  }
  std::string impact =
      "Impacts (the load history on the block; sliding with its toe held, rocking with its "
      "base held): slide " + num(st.slide.max_displacement, 3) + " m";
  impact += st.slide.first_slip >= 0.0 ? " (first slip at " + num(st.slide.first_slip, 4) + " s)"
                                        : " (it never slips)";
  impact += "; rocking: uplift moment " + num(st.rock.uplift_right / 1e3, 3) + " / " +
            num(st.rock.uplift_left / 1e3, 3) + " kN m/m about the right / left corner, tipping "
            "angles " + num(st.rock.alpha_right, 3) + " / " + num(st.rock.alpha_left, 3) +
            " rad; largest rotation " + num(st.rock.max_rotation, 3) + " rad";
  if (st.rock.first_uplift >= 0.0) impact += ", first uplift at " + num(st.rock.first_uplift, 4) + " s";
  impact += st.rock.overturned ? ", overturned at " + num(st.rock.overturned_at, 4) + " s"
                               : ", " + std::to_string(st.rock.impacts) + " landings";
  doc.line(impact + ".");
}

std::string at_node(const FeMesh& mesh, int node) {
  return std::to_string(node) + " at (" + num(mesh.nodes(node, 0)) + ", " +
         num(mesh.nodes(node, 1)) + ") m";
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t k = 0; k < items.size(); ++k)
    s += (k == 0 ? "" : k + 1 == items.size() ? " and " : ", ") + items[k];
  return s;
}

/// The stress history recorded at a node (a critical node or a node probe), if any.
struct History {
  const std::vector<double>*t = nullptr, *sxx = nullptr, *syy = nullptr, *sxy = nullptr,
  *vm = nullptr;
};
History recorded_history(const CoupledRunResult& run, int node) {
  for (const auto& h : run.critical)
    if (h.node == node) return {&h.t, &h.sigma_xx, &h.sigma_yy, &h.sigma_xy, &h.von_mises};
  for (const auto& h : run.fe.probes)
    if (h.node == node) return {&h.t, &h.sigma_xx, &h.sigma_yy, &h.sigma_xy, &h.von_mises};
  return {};
}

/// One paragraph per singular corner that carries a peak of the report: what peaks there, and
/// the value at the nearest node one element away (from its recorded history when it has one,
/// else at the snapshot where the corner is highest).
std::vector<std::string> corner_notes(const Scene& scene, const FeMesh& mesh,
                                      const CoupledRunResult& run) {
  std::vector<std::string> notes;
  for (const SingularCorner& c : singular_corners(scene, mesh)) {
    std::vector<std::string> peaks;
    bool tension = false, compression = false, von_mises = false;
    if (run.max_tension_node == c.node) {
      peaks.push_back("the peak principal tension (" + mpa(run.max_tension) + ")");
      tension = true;
    }
    if (run.max_compression_node == c.node) {
      peaks.push_back("the peak principal compression (" + mpa(run.max_compression) + ")");
      compression = true;
    }
    for (std::size_t k = 0; k < run.critical.size(); ++k)
      if (run.critical[k].node == c.node) {
        peaks.push_back("critical_" + std::to_string(k + 1) + " (peak von Mises " +
                        mpa(run.critical[k].max_von_mises) + ")");
        von_mises = true;
      }
    for (const auto& p : run.fe.probes)
      if (p.node == c.node) {
        peaks.push_back("the probe " + p.name + " (peak von Mises " + mpa(p.max_von_mises) + ")");
        von_mises = true;
      }
    if (peaks.empty()) continue;
    std::string note =
        "Node " + at_node(mesh, c.node) + ", " + c.where + ", carries " + joined(peaks) + ".";
    const std::vector<int> near = nodes_one_element_away(scene, mesh, c.node);
    if (!near.empty()) {
      const int v = near.front();
      const History h = recorded_history(run, v);
      if (h.t) {
        double pt = 0.0, pc = 0.0, pv = 0.0;
        for (std::size_t k = 0; k < h.t->size(); ++k) {
          pt = std::max(pt, principal_tension((*h.sxx)[k], (*h.syy)[k], (*h.sxy)[k]));
          pc = std::max(pc, principal_compression((*h.sxx)[k], (*h.syy)[k], (*h.sxy)[k]));
          pv = std::max(pv, (*h.vm)[k]);
        }
        std::vector<std::string> values;
        if (tension) values.push_back(mpa(pt) + " principal tension");
        if (compression) values.push_back(mpa(pc) + " principal compression");
        if (von_mises) values.push_back(mpa(pv) + " von Mises");
        note += " One element away, node " + at_node(mesh, v) + " peaks at " + joined(values) +
                " (its recorded history).";
      } else {
        const CoupledSnapshot* top = nullptr;
        for (const auto& s : run.snapshots)
          if (s.von_mises.size() > c.node && (!top || s.von_mises(c.node) > top->von_mises(c.node)))
            top = &s;
        note += " One element away, node " + at_node(mesh, v) + " has no recorded history";
        if (top)
          note += "; at t = " + num(top->t, 3) + " s, the snapshot where the corner is highest, " +
                  "its von Mises stress is " + mpa(top->von_mises(v)) + " against " +
                  mpa(top->von_mises(c.node)) + " at the corner";
        note += ".";
      }
    }
    notes.push_back(note);
  }
  return notes;
}

bool at_singular_corner(const std::vector<SingularCorner>& corners, int node) {
  return std::any_of(corners.begin(), corners.end(),
                     [node](const SingularCorner& c) { return c.node == node; });
}

/// The checks' values rerun at DT/2, h/2 and 2 k_n (DesignSensitivity), or why there are none.
void sensitivity_section(Document& doc, const DesignOutcome& d) {
  doc.heading("Sensitivity");
  if (!d.sensitivity) {
    doc.line("Not run for this design (it ran with --no-sensitivity, or from the wizard, which "
             "does not run them yet): `impactwall design` reruns the scene with the time step "
             "halved, the element size halved and the contact stiffness doubled, and shows how "
             "far each check's value moves.");
    return;
  }
  const DesignSensitivity& sv = *d.sensitivity;
  if (sv.ensemble_samples > 0)
    doc.line("Measured on the ensemble: the run's column is the check on the 95th percentiles of "
             "its " + std::to_string(sv.ensemble_samples) + " rock paths, each rerun an ensemble "
             "of the same paths (the same packing seeds) with its change. A single rock path is "
             "chaotic, so a rerun of one path changes the path with the step or the mesh; the "
             "percentiles measure the discretization. The last column gives the percentile's own "
             "95 % interval as a share of its value: a change within it cannot be told from "
             "the sampling.");
  doc.line("Each check's value (its utilization; the demand where the capacity is 0) in this run "
           "and in three reruns of the scene: DT halved; DT and the element size h halved; DT "
           "halved and the contact stiffness k_n doubled. The reruns share DT/2, because the "
           "staggered interface's step limit falls with the lightest node's mass and with k_n, "
           "so h and k_n are compared with the DT/2 rerun and DT/2 with this run. A value "
           "converges when every change is below " + num(100.0 * sv.tolerance, 2) + " %. The "
           "reruns took " + num(sv.wall_time_s, 3) + " s of wall time (this run: " +
           num(sv.run_wall_time_s, 3) + " s).");
  auto pct = [&](int axis, std::size_t c) {
    const std::optional<double> x = sv.change(axis, c);
    if (!x) return std::string("-");
    if (std::isinf(*x)) return std::string("from 0");
    return num(100.0 * *x, 2) + " %";
  };
  std::vector<std::vector<std::string>> rows;
  int converged = 0;
  for (std::size_t c = 0; c < sv.checks.size(); ++c) {
    std::vector<std::string> row = {sv.checks[c], num(sv.run[c], 3)};
    for (const SensitivityVariant& v : sv.variants)
      row.push_back(c < v.values.size() ? num(v.values[c], 3) : std::string("-"));
    for (int axis = 0; axis < 3; ++axis) row.push_back(pct(axis, c));
    const bool ok = sv.converged(c);
    converged += ok ? 1 : 0;
    row.push_back(ok ? "yes" : "NO");
    if (sv.ensemble_samples > 0)
      row.push_back(c < sv.sampling.size() && std::isfinite(sv.sampling[c])
                        ? "+-" + num(100.0 * sv.sampling[c], 2) + " %"
                        : std::string("-"));
    rows.push_back(row);
  }
  if (sv.ensemble_samples > 0)
    doc.table({"check", "p95", "DT/2", "DT/2, h/2", "DT/2, 2 k_n", "dDT", "dh", "dk_n", "conv.",
               "interval"},
              rows, {0.18, 0.08, 0.08, 0.09, 0.1, 0.09, 0.09, 0.09, 0.07, 0.13});
  else
    doc.table({"check", "run", "DT/2", "DT/2, h/2", "DT/2, 2 k_n", "dDT", "dh", "dk_n", "conv."},
              rows, {0.2, 0.09, 0.09, 0.1, 0.11, 0.1, 0.1, 0.1, 0.07});
  for (const SensitivityVariant& v : sv.variants)
    if (v.status != "ok")
      doc.line("Rerun " + v.name + ": " + v.status + (v.message.empty() ? "" : " (" + v.message + ")") +
               ".");
  if (sv.replay && sv.replay->status == "ok") {
    const WallReplay& w = *sv.replay;
    doc.line("The wall under this run's own rock loads (one way, the rock path kept): the rocks' "
             "load on the wall, FE step by FE step, applied to the same wall at DT/2 and to the "
             "wall with h/2 at DT/2. The concrete checks read the wall's response; the others "
             "read the rocks' loads, which are this run's. " + num(w.wall_time_s, 3) + " s.");
    std::vector<std::vector<std::string>> wrows;
    for (std::size_t c = 0; c < w.checks.size(); ++c) {
      auto wpct = [&](int axis) {
        const std::optional<double> x = w.change(axis, c);
        return x ? num(100.0 * *x, 2) + " %" : std::string("-");
      };
      wrows.push_back({w.checks[c], num(w.run[c], 3), num(w.dt_half[c], 3), num(w.h_half[c], 3),
                       wpct(0), wpct(1)});
    }
    doc.table({"check", "run", "DT/2", "DT/2, h/2", "dDT", "dh"}, wrows,
              {0.3, 0.14, 0.14, 0.14, 0.14, 0.14});
  } else if (sv.replay) {
    doc.line("The wall under this run's own rock loads: " + sv.replay->status +
             (sv.replay->message.empty() ? "" : " (" + sv.replay->message + ")") + ".");
  }
  doc.line(std::to_string(converged) + " of " + std::to_string(sv.checks.size()) +
           " checks converge. A change on halving DT or doubling k_n also carries another rock "
           "path (the rocks' motion is chaotic); the ensemble (--ensemble N) measures that part "
           "on its own.");
}

/// One page per check: its value against the capacity, what governs it, how far it moves under
/// the sensitivity reruns, and what would make it pass.
void check_pages(Document& doc, const CoupledRunResult& run, const DesignOutcome& d) {
  const std::vector<CheckExplanation> why = explain_checks(run, d);
  for (std::size_t i = 0; i < d.checks.size() && i < why.size(); ++i) {
    const standards::Check& c = d.checks[i];
    doc.new_page();
    doc.heading("Check " + std::to_string(i + 1) + " of " + std::to_string(d.checks.size()) +
                ": " + c.name);
    const std::string unit = c.unit == "-" ? "" : " " + c.unit;
    doc.line(std::string(c.pass ? "pass" : "FAIL") + ": demand " + num(c.demand, 4) + unit +
                 " against capacity " + num(c.capacity, 4) + unit + ", utilization " +
                 num(c.utilization, 3),
             true, 12);
    doc.line("Clause: " + c.clause + (c.unconfirmed ? " [UNCONFIRMED default]" : "") + ".");
    if (!c.note.empty()) doc.line("Note: " + c.note + ".");
    doc.line("What governs it", true);
    doc.line(why[i].governing);
    doc.line("Its sensitivity", true);
    if (!d.sensitivity) {
      doc.line("Not measured (no sensitivity reruns: see the Sensitivity section).");
    } else {
      const DesignSensitivity& sv = *d.sensitivity;
      std::size_t k = 0;
      while (k < sv.checks.size() && sv.checks[k] != c.name) ++k;
      if (k == sv.checks.size()) {
        doc.line("Not in the sensitivity table.");
      } else {
        std::string line = "Its " + sv.quantity[k] + " " + num(sv.run[k], 3);
        const char* axis[] = {"halving DT", "halving the element size", "doubling k_n"};
        for (int a = 0; a < 3; ++a) {
          const std::optional<double> x = sv.change(a, k);
          line += std::string(a == 0 ? "; " : ", ") + axis[a] + " moves it " +
                  (!x ? std::string("(not measured)")
                      : std::isinf(*x) ? std::string("away from 0")
                                       : "by " + num(100.0 * *x, 3) + " %");
        }
        doc.line(line + (sv.converged(k) ? ": converged within " : ": NOT converged within ") +
                 num(100.0 * sv.tolerance, 2) + " % (the Sensitivity section says why).");
        // The wall's own discretization on this run's rock path, where it was replayed.
        if (sv.replay && sv.replay->status == "ok")
          for (std::size_t w = 0; w < sv.replay->checks.size(); ++w) {
            if (sv.replay->checks[w] != c.name) continue;
            const std::optional<double> dt = sv.replay->change(0, w), dh = sv.replay->change(1, w);
            if (dt && dh && std::isfinite(*dt) && std::isfinite(*dh))
              doc.line("Under this run's own rock loads (the rock path kept), halving DT moves it "
                       "by " + num(100.0 * *dt, 3) + " % and halving the element size by " +
                       num(100.0 * *dh, 3) + " %: the wall's discretization " +
                       (*dt < sv.tolerance && *dh < sv.tolerance ? "converged" : "NOT converged") +
                       " within " + num(100.0 * sv.tolerance, 2) + " %; the rest of the change "
                       "above is the rock path's and the contact stiffness's.");
          }
      }
    }
    doc.line("What would pass", true);
    doc.line(why[i].remedy);
  }
}

}  // namespace

namespace {

/// The report's first page: verdict.
void verdict_page(Document& doc, const ReportInputs& in,
                  const std::vector<SingularCorner>& corners) {
  const Scene& scene = *in.scene;
  const CoupledRunResult& run = *in.run;
  const DesignOutcome& d = *in.design;
  doc.line("impactwall design report", true, 18);
  doc.line(scene.title.empty() ? scene.source_path : scene.title, false, 12);
  doc.skip(20);
  doc.heading("Verdict");
  doc.line(std::string("Verdict: ") + (d.pass ? "PASS" : "FAIL") + " under " + d.code_name, true,
           16);
  doc.line("Governing check: " + d.governing + " (utilization " + num(d.governing_utilization, 3) +
           ")");
  int failing = 0;
  for (const auto& c : d.checks) failing += c.pass ? 0 : 1;
  doc.line(std::to_string(d.checks.size()) + " checks, " + std::to_string(failing) + " failing.");
  if (!d.ensemble) {
    doc.line("This verdict rests on one rock path. The rocks' paths are chaotic: another packing "
             "seed or time step moves the peaks by tens of per cent (docs/accuracy.md); "
             "`impactwall design --ensemble N` checks the 95th percentiles over N paths.");
  } else {
    const DesignEnsemble& e = *d.ensemble;
    doc.line(std::string("Verdict over ") + std::to_string(e.finished) + " rock paths: " +
                 (e.pass ? "PASS" : "FAIL") + " (governing: " + e.governing + ", utilization " +
                 num(e.governing_utilization, 3) + ")",
             true, 12);
    const bool upper = e.rank_high <= e.finished;
    doc.line("The checks above are this run's, on one rock path. Over " +
             std::to_string(e.finished) + " of " + std::to_string(e.samples) +
             " paths (each packing seed drawn: " + joined(e.varied) + "; " +
             num(e.wall_time_s, 3) + " s of wall time) the design code's checks on the 95th "
             "percentiles (nearest rank " + std::to_string(e.rank_p95) + ") give the table "
             "below; the interval is the checks at the order statistics of ranks " +
             std::to_string(e.rank_low) + " and " +
             (upper ? std::to_string(e.rank_high) : std::string("(none)")) +
             ", which bound the 95th percentile with " + num(100.0 * e.coverage, 3) +
             " % confidence" +
             (upper ? std::string(".")
                    : std::string(": no upper bound at this sample size (a two-sided 95 % "
                                  "interval needs at least 72 samples).")));
    std::vector<std::vector<std::string>> rows;
    for (const DesignEnsembleCheck& c : e.checks)
      rows.push_back({c.name, num(c.utilization, 3),
                      (c.utilization_low ? num(*c.utilization_low, 3) : std::string("-")) +
                          " .. " +
                          (c.utilization_high ? num(*c.utilization_high, 3) : std::string("-")),
                      c.pass ? "pass" : "FAIL"});
    doc.table({"check", "utilization at p95", "95 % interval", ""}, rows, {0.4, 0.2, 0.25, 0.15});
  }
  doc.line("Rocks: " + std::to_string(run.dem.discs_initial) + " released, " +
           std::to_string(run.retained) + " retained, " + std::to_string(run.passed) +
           " passed over the wall, " + std::to_string(run.dem.discs_removed) +
           " left the domain; highest rock point at the wall " + num(run.highest_at_wall, 3) +
           " m; 95th-percentile speed at the wall " + num(run.speed_95_at_wall, 3) + " m/s.");
  const bool tension_corner = at_singular_corner(corners, run.max_tension_node);
  const bool compression_corner = at_singular_corner(corners, run.max_compression_node);
  std::string corner_remark;
  if (tension_corner && compression_corner)
    corner_remark = run.max_tension_node == run.max_compression_node
                        ? " Both sit at a singular corner"
                        : " Both sit at singular corners";
  else if (tension_corner)
    corner_remark = " The tension sits at a singular corner";
  else if (compression_corner)
    corner_remark = " The compression sits at a singular corner";
  if (!corner_remark.empty())
    corner_remark += ", where the peak grows with mesh refinement (see the note under Checks).";
  if (d.results.section_computed)
    doc.line("The concrete checks read the " + d.results.section_name + " section: its N and M "
             "over a linear stress distribution give " +
             num(d.results.section_tension / 1e6, 3) + " MPa of edge tension (t = " +
             num(d.results.section_tension_time, 3) + " s) and " +
             num(d.results.section_compression / 1e6, 3) + " MPa of edge compression (t = " +
             num(d.results.section_compression_time, 3) +
             " s). The section's resultants converge with the mesh; the nodal peaks below are "
             "local (under a rock, or at a corner where the elastic stress is singular).");
  doc.line("Peak principal tension " + num(run.max_tension / 1e6, 4) + " MPa at node " +
           std::to_string(run.max_tension_node) + " (t = " + num(run.max_tension_time, 3) +
           " s); peak principal compression " + num(run.max_compression / 1e6, 4) +
           " MPa at node " + std::to_string(run.max_compression_node) + " (t = " +
           num(run.max_compression_time, 3) + " s)." + corner_remark);
  doc.line("Coupled energy balance error " + num(100.0 * run.max_relative_energy_error, 3) +
           " % (FE-DEM ledger).");
  bool unconfirmed = false;
  for (const auto& c : d.checks) unconfirmed = unconfirmed || c.unconfirmed;
  if (unconfirmed)
    doc.line("Some required factors are code defaults the sources could not confirm; they are "
             "marked UNCONFIRMED in the checks table and should be confirmed against the code "
             "text before signing.");

}

/// The report's basis of design and inputs.
void basis_page(Document& doc, const ReportInputs& in,
                const std::vector<SingularCorner>& /*corners*/) {
  const Scene& scene = *in.scene;
  const FeMesh& mesh = *in.mesh;
  const CoupledRunResult& run = *in.run;
  const DesignOutcome& d = *in.design;
  doc.new_page();
  doc.heading("Basis of design");
  const standards::DesignInputs& di = d.inputs;
  doc.table({"item", "value", "source"},
            {{"design code", d.code_name, "designer ([design].code)"},
             {"risk to lives", std::string(standards::risk_name(di.risk_life)) + " - " +
                                   standards::nbr11682_degree_of_safety(di.risk_life),
              "NBR 11682:1991 degrees of safety (secondary source)"},
             {"risk to property", std::string(standards::risk_name(di.risk_property)) + " - " +
                                      standards::nbr11682_degree_of_safety(di.risk_property),
              "NBR 11682:1991 degrees of safety (secondary source)"},
             {"concrete", di.concrete + ", gamma_c = " + num(di.gamma_c, 3), "EN 1992-1-1 table 3.1"},
             {"base friction", num(di.base_friction, 3), "designer"},
             {"freeboard", num(di.freeboard, 3) + " m", "designer"},
             {"design volume x storage factor",
              num(di.design_volume, 3) + " m3/m x " + num(di.storage_factor, 3),
              "designer (NBR 11682, impact walls)"},
             {"service life", num(di.service_life_years, 3) + " years", "designer"},
             {"allowed slide / rotation under the impacts",
              num(di.allowed_slide, 3) + " m / " + num(di.allowed_rotation, 3) + " rad",
              "designer (no code value confirmed)"},
             {"bearing capacity",
              di.bearing_capacity > 0.0 ? num(di.bearing_capacity / 1e3, 4) + " kPa" : "not given",
              "designer"},
             {"what a rock stands for",
              scene.dem.blocks
                  ? "one block: each disc a sphere of its radius, its load spread over an "
                    "effective width b = " + num(scene.dem.effective_width, 3) +
                        " m of wall (mass rho 4/3 pi r^3 / b per metre)"
                  : "a row of rocks: each disc a cylinder along the wall, " +
                        num(scene.dem.thickness, 3) + " m long (mass rho pi r^2 per metre)",
              "designer ([dem] rocks; docs/design.md)"},
             {"wall base", base_statement(scene), "designer ([[supports]])"}},
            {0.25, 0.45, 0.30});
  doc.heading("Inputs");
  const BodySpec& body = scene.bodies.front();
  const MaterialSpec& mat = scene.material(body.material);
  std::vector<std::vector<std::string>> inputs = {
      {"wall", "trapezoid, height " + num(body.geometry.height, 3) + " m, base " +
                   num(body.geometry.base_width, 3) + " m, top " + num(body.geometry.top_width, 3) +
                   " m; " + std::to_string(mesh.n_elements()) + (mesh.order == 1 ? " T3" : " T6") +
                   " elements, " + std::to_string(mesh.n_nodes()) + " nodes"},
      {"wall material", mat.name + ": E = " + num(mat.youngs_modulus / 1e9, 4) + " GPa, nu = " +
                            num(mat.poisson_ratio, 3) + ", rho = " + num(mat.density, 4) + " kg/m3"},
      {"rocks", std::to_string(run.dem.discs_initial) + " discs, k_n = " +
                    num(run.dem.normal_stiffness, 4) + " N/m" +
                    (run.dem.stiffness_auto ? " (auto)" : "")},
      {"coupling", run.mode + ", " + std::to_string(run.pinballs) + " pinballs, " +
                       std::to_string(run.substeps) + " DEM steps per FE step"},
      {"time steps", "FE DT = " + num(run.fe_dt, 4) + " s, DEM dt = " + num(run.dem_dt, 4) +
                         " s (critical " + num(run.dem.dt_critical, 4) + " s), " +
                         num(run.dem.duration, 4) + " s simulated"},
      {"accuracy", accuracy_statement(scene, run)}};
  for (const auto& m : scene.dem.materials)
    inputs.push_back({"rock material " + m.name,
                      "rho = " + num(m.rho, 4) + " kg/m3, e_n = " + num(m.e_n, 3) +
                          ", e_t = " + num(m.e_t, 3) + ", mu = " +
                          num(m.mu, 3)});
  doc.table({"input", "value"}, inputs, {0.25, 0.75});

}

/// The report's checks.
void checks_page(Document& doc, const ReportInputs& in,
                 const std::vector<SingularCorner>& /*corners*/) {
  const Scene& scene = *in.scene;
  const FeMesh& mesh = *in.mesh;
  const CoupledRunResult& run = *in.run;
  const DesignOutcome& d = *in.design;
  doc.heading("Checks");
  std::vector<std::vector<std::string>> rows;
  for (const auto& c : d.checks)
    rows.push_back({c.name, num(c.demand, 4) + " " + c.unit, num(c.capacity, 4) + " " + c.unit,
                    num(c.utilization, 3), c.pass ? "pass" : "FAIL",
                    c.clause + (c.unconfirmed ? " [UNCONFIRMED default]" : "") +
                        (c.note.empty() ? "" : "; " + c.note)});
  doc.table({"check", "demand", "capacity", "util.", "", "clause / note"}, rows,
            {0.15, 0.14, 0.14, 0.07, 0.06, 0.44});
  stability_section(doc, d.stability, d.checks);
  const std::vector<std::string> notes = corner_notes(scene, mesh, run);
  if (!notes.empty()) {
    doc.line("Peaks at singular corners", true);
    doc.line("Where a fixed edge meets a free face (or the outline turns inward) the elastic "
             "stress is singular: the peak there grows without bound as the mesh is refined, so "
             "it measures the mesh as much as the concrete. Compare it with the value one element "
             "away.");
    for (const auto& n : notes) doc.line(n);
    // Measured on this wall: the same corner under a static load on two meshes.
    for (const CornerMeshCheck& c : d.corner_mesh) {
      std::string line = "Measured on this wall (static, 1 MPa on the impact face, the run's "
                         "supports): at node " + std::to_string(c.node) + " von Mises goes from " +
                         mpa(c.corner_coarse) + " on the run's mesh (" +
                         std::to_string(c.elements_coarse) + " elements) to " +
                         mpa(c.corner_fine) + " at half the element size (" +
                         std::to_string(c.elements_fine) + " elements), " +
                         num(100.0 * (c.corner_fine / c.corner_coarse - 1.0), 3) + " %";
      if (c.inside_coarse > 0.0)
        line += "; one element away, at (" + num(c.inside.x(), 4) + ", " + num(c.inside.y(), 4) +
                ") m, it goes from " + mpa(c.inside_coarse) + " to " + mpa(c.inside_fine) + " (" +
                num(100.0 * (c.inside_fine / c.inside_coarse - 1.0), 3) + " %)";
      doc.line(line + ".");
    }
    if (!d.corner_mesh_not_measured.empty())
      doc.line("Not measured against the mesh on this wall: " + d.corner_mesh_not_measured + ".");
  }

  sensitivity_section(doc, d);
  check_pages(doc, run, d);

}

/// The report's geometry and snapshots.
void geometry_page(Document& doc, const ReportInputs& in,
                   const std::vector<SingularCorner>& /*corners*/) {
  const Scene& scene = *in.scene;
  const FeMesh& mesh = *in.mesh;
  const CoupledRunResult& run = *in.run;
  doc.new_page();
  doc.heading("Geometry, mesh and snapshots");
  double vm_max = 0.0, u_max = 0.0;
  std::array<double, 4> box{1e300, 1e300, -1e300, -1e300};
  for (int n = 0; n < mesh.n_nodes(); ++n) {
    box[0] = std::min(box[0], mesh.nodes(n, 0));
    box[1] = std::min(box[1], mesh.nodes(n, 1));
    box[2] = std::max(box[2], mesh.nodes(n, 0));
    box[3] = std::max(box[3], mesh.nodes(n, 1));
  }
  for (const auto& s : run.snapshots) {
    if (s.von_mises.size()) vm_max = std::max(vm_max, s.von_mises.maxCoeff());
    if (s.displacement.size()) u_max = std::max(u_max, s.displacement.cwiseAbs().maxCoeff());
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      box[0] = std::min(box[0], s.x[i] - s.radius[i]);
      box[1] = std::min(box[1], s.y[i] - s.radius[i]);
      box[2] = std::max(box[2], s.x[i] + s.radius[i]);
      box[3] = std::max(box[3], s.y[i] + s.radius[i]);
    }
  }
  const double wall_h = mesh.nodes.col(1).maxCoeff() - mesh.nodes.col(1).minCoeff();
  const double magnify = u_max > 0.0 ? std::pow(10.0, std::floor(std::log10(0.02 * wall_h / u_max)))
                                     : 1.0;
  doc.line("Wall coloured by nodal von Mises stress, blue 0 to red " + num(vm_max / 1e6, 4) +
           " MPa (the largest over the snapshots); slope and ground dark lines; displacements "
           "magnified " +
           num(std::max(1.0, magnify), 3) + " times; rocks brown. Mesh: " +
           std::to_string(mesh.n_elements()) + " elements.");
  const double panel_w = 0.5 * doc.width() - 10, panel_h = 0.6 * panel_w;
  for (std::size_t k = 0; k < run.snapshots.size(); ++k) {
    if (k % 2 == 0) doc.need(panel_h + 10);
    const double x = (k % 2 == 0) ? 0.0 : panel_w + 20;
    draw_scene(doc.p(), QRectF(x, doc.y(), panel_w, panel_h), mesh, run.snapshots[k], vm_max,
               std::max(1.0, magnify), box, scene.dem.boundaries);
    if (k % 2 == 1 || k + 1 == run.snapshots.size()) doc.skip(panel_h + 12);
  }

}

/// The report's histories.
void histories_page(Document& doc, const ReportInputs& in,
                    const std::vector<SingularCorner>& corners) {
  const CoupledRunResult& run = *in.run;
  doc.new_page();
  doc.heading("Histories");
  const QColor colours[] = {QColor(200, 30, 30), QColor(30, 90, 200), QColor(20, 150, 60),
                            QColor(150, 60, 170), QColor(230, 140, 0)};
  std::vector<Series> vm;
  std::size_t colour = 0;
  for (std::size_t k = 0; k < run.critical.size(); ++k) {
    Series s{"critical_" + std::to_string(k + 1) + " (node " + std::to_string(run.critical[k].node) + ")",
             &run.critical[k].t, {}, colours[colour++ % 5]};
    for (double v : run.critical[k].von_mises) s.y.push_back(v / 1e6);
    vm.push_back(std::move(s));
  }
  const ProbeHistory* corner = nullptr;
  for (const auto& p : run.fe.probes)
    if (p.name == "bottom_right") corner = &p;
  if (!corner && !run.fe.probes.empty()) corner = &run.fe.probes.front();
  if (corner) {
    Series s{corner->name, &corner->t, {}, colours[colour++ % 5]};
    for (double v : corner->von_mises) s.y.push_back(v / 1e6);
    vm.push_back(std::move(s));
  }
  doc.plot("von Mises stress at the critical nodes and at " +
               std::string(corner ? corner->name : "the probe"),
           "MPa", vm);
  {
    std::vector<std::string> at_corners;
    for (std::size_t k = 0; k < run.critical.size(); ++k)
      if (at_singular_corner(corners, run.critical[k].node))
        at_corners.push_back("critical_" + std::to_string(k + 1));
    if (corner && at_singular_corner(corners, corner->node)) at_corners.push_back(corner->name);
    if (!at_corners.empty())
      doc.line(
          joined(at_corners) +
          (at_corners.size() == 1 ? " sits at a singular corner" : " sit at singular corners") +
          ": the peak there grows with mesh refinement (see the note under Checks).");
  }
  if (corner) {
    std::vector<Series> comp;
    Series a{"sigma_xx", &corner->t, {}, colours[0]}, b{"sigma_yy", &corner->t, {}, colours[1]},
        c{"sigma_xy", &corner->t, {}, colours[2]};
    for (std::size_t k = 0; k < corner->t.size(); ++k) {
      a.y.push_back(corner->sigma_xx[k] / 1e6);
      b.y.push_back(corner->sigma_yy[k] / 1e6);
      c.y.push_back(corner->sigma_xy[k] / 1e6);
    }
    comp = {a, b, c};
    doc.plot("Stress components at " + corner->name, "MPa", comp);
  }
  for (const auto& sec : run.fe.sections) {
    Series n{"N [kN]", &sec.t, {}, colours[0]}, v{"V [kN]", &sec.t, {}, colours[1]},
        m{"M [kN m]", &sec.t, {}, colours[2]};
    for (std::size_t k = 0; k < sec.t.size(); ++k) {
      n.y.push_back(sec.normal[k] / 1e3);
      v.y.push_back(sec.shear[k] / 1e3);
      m.y.push_back(sec.moment[k] / 1e3);
    }
    doc.plot("Base section resultants '" + sec.name + "' (per metre of wall)", "kN, kN m",
             {n, v, m});
  }

}

/// The report's energy ledger.
void ledger_section(Document& doc, const ReportInputs& in,
                    const std::vector<SingularCorner>& /*corners*/) {
  const CoupledRunResult& run = *in.run;
  doc.heading("Energy ledger");
  const DemEnergy& e = run.dem.final_energy;
  doc.table({"term", "energy [J]"},
            {{"rocks: kinetic at the end", num(e.kinetic, 5)},
             {"rocks: potential (from t = 0)", num(e.potential, 5)},
             {"contact springs (normal + tangential)", num(e.spring_normal + e.spring_tangential, 5)},
             {"dissipated: normal dashpots", num(e.damping_normal, 5)},
             {"dissipated: tangential dashpots", num(e.damping_tangential, 5)},
             {"dissipated: friction", num(e.friction, 5)},
             {"dissipated: rolling, drag", num(e.rolling + e.drag, 5)},
             {"carried out of the domain", num(e.removed, 5)},
             {"work of the rocks on the wall", num(run.transferred, 5)},
             {"work received by the wall (FE)", num(run.received, 5)},
             {"coupled balance error (largest, relative)", num(100.0 * run.max_relative_energy_error, 3) + " %"}},
            {0.6, 0.4});

}

/// The report's validation appendix.
void validation_appendix(Document& doc, const ReportInputs& in,
                         const std::vector<SingularCorner>& /*corners*/) {
  doc.new_page();
  doc.heading("Validation appendix");
  if (in.validation) {
    std::vector<std::vector<std::string>> vrows;
    for (const auto& r : in.validation->rows)
      vrows.push_back({r.case_name, r.quantity, r.element + " " + r.mesh,
                       num(r.value, 6) + " " + r.unit, num(r.error_percent, 3) + " % vs " + r.versus,
                       r.indicative ? "info" : r.pass ? "pass" : "FAIL"});
    doc.line("The method against analytic answers (impactwall validate --quick; docs/validation.md "
             "has the full tables).");
    doc.table({"case", "quantity", "element, mesh", "value", "error", ""}, vrows,
              {0.13, 0.17, 0.27, 0.15, 0.2, 0.08}, 7.0);
  } else {
    doc.line("Validation appendix skipped (not run for this report).");
  }

}

/// The report's provenance.
void provenance_section(Document& doc, const ReportInputs& in,
                        const std::vector<SingularCorner>& /*corners*/) {
  const Scene& scene = *in.scene;
  const CoupledRunResult& run = *in.run;
  doc.heading("Provenance");
  std::vector<std::vector<std::string>> provenance = {
      {"program", in.program_version},
      {"scene", scene.source_path},
      {"scene SHA-256", scene.sha256},
      {"overrides", [&] {
         std::string s;
         for (const auto& o : scene.overrides) s += (s.empty() ? "" : "; ") + o;
         return s.empty() ? std::string("none") : s;
       }()},
      {"date", in.date},
      {"results", in.results_dir + "/results.h5, summary.json, probes.csv"},
      {"run", std::to_string(run.fe.steps) + " FE steps, " + std::to_string(run.dem.steps) +
                  " DEM steps, wall time " + num(run.wall_time_s, 3) + " s"}};
  if (!in.rebuilt.empty()) provenance.push_back({"report rebuilt", in.rebuilt});
  doc.table({"item", "value"}, provenance, {0.25, 0.75});
}

}  // namespace

void write_report_pdf(const std::string& path, const ReportInputs& in) {
  ensure_gui();
  const std::vector<SingularCorner> corners = singular_corners(*in.scene, *in.mesh);
  Document doc(path);
  verdict_page(doc, in, corners);
  basis_page(doc, in, corners);
  checks_page(doc, in, corners);
  geometry_page(doc, in, corners);
  histories_page(doc, in, corners);
  ledger_section(doc, in, corners);
  validation_appendix(doc, in, corners);
  provenance_section(doc, in, corners);
}

}  // namespace iw

// The outputs of `impactwall ensemble` painted with Qt (see ensemble_report.h).
#include "reports/ensemble_report.h"
#include "reports/qt_paint.h"

#include <QColor>
#include <QFont>
#include <QGuiApplication>
#include <QImage>
#include <QMarginsF>
#include <QPageLayout>
#include <QPageSize>
#include <QPainter>
#include <QPdfWriter>
#include <QPen>
#include <QPointF>
#include <QRectF>
#include <QString>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace iw {

namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }

std::string num(double v, const char* f = "%.4g") {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

const EnsemblePercentiles* find_stats(const EnsembleResult& r, const std::string& name) {
  for (const auto& p : r.stats)
    if (p.name == name) return &p;
  return nullptr;
}

/// One histogram (20 bins over [min, max]) with the p50, p95 and p99 lines, into an image.
QImage histogram_image(const EnsemblePercentiles& p, const std::string& what) {
  ensure_gui();
  const int w = 1000, h = 650;
  QImage img(w, h, QImage::Format_ARGB32);
  img.fill(Qt::white);
  QPainter painter(&img);
  painter.setRenderHint(QPainter::Antialiasing);
  QFont font("DejaVu Sans");
  font.setPixelSize(20);
  painter.setFont(font);
  painter.setPen(Qt::black);
  painter.drawText(QRectF(0, 8, w, 34), Qt::AlignCenter,
                   q(p.name + " [" + p.unit + "]: " + what));
  const double left = 90, right = w - 80, top = 60, bottom = h - 80;
  constexpr int bins = 20;
  double lo = p.n > 0 ? p.min : 0.0, hi = p.n > 0 ? p.max : 1.0;
  if (!(hi > lo)) {
    const double pad = std::max(std::abs(lo) * 0.05, 1e-12);
    lo -= pad;
    hi += pad;
  }
  std::vector<int> count(bins, 0);
  for (double x : p.values) {
    const int b = std::clamp(static_cast<int>((x - lo) / (hi - lo) * bins), 0, bins - 1);
    ++count[static_cast<std::size_t>(b)];
  }
  const int cmax = std::max(1, *std::max_element(count.begin(), count.end()));
  auto px = [&](double x) { return left + (x - lo) / (hi - lo) * (right - left); };
  auto py = [&](double c) { return bottom - c / cmax * (bottom - top); };
  font.setPixelSize(15);
  painter.setFont(font);
  for (int k = 0; k <= cmax; k += std::max(1, cmax / 5)) {
    painter.setPen(QPen(QColor(225, 225, 225), 1));
    painter.drawLine(QPointF(left, py(k)), QPointF(right, py(k)));
    painter.setPen(Qt::black);
    painter.drawText(QRectF(0, py(k) - 11, left - 8, 22), Qt::AlignRight | Qt::AlignVCenter,
                     QString::number(k));
  }
  painter.setBrush(QColor(31, 119, 180, 170));
  painter.setPen(QPen(QColor(20, 70, 120), 1));
  for (int b = 0; b < bins; ++b)
    if (count[static_cast<std::size_t>(b)] > 0)
      painter.drawRect(QRectF(px(lo + (hi - lo) * b / bins), py(count[static_cast<std::size_t>(b)]),
                              (right - left) / bins, bottom - py(count[static_cast<std::size_t>(b)])));
  painter.setBrush(Qt::NoBrush);
  painter.setPen(QPen(Qt::black, 1.5));
  painter.drawRect(QRectF(left, top, right - left, bottom - top));
  for (int t = 0; t <= 4; ++t) {
    const double x = lo + (hi - lo) * t / 4.0;
    painter.drawText(QRectF(px(x) - 80, bottom + 6, 160, 22), Qt::AlignHCenter, q(num(x)));
  }
  painter.drawText(QRectF(left, h - 48, right - left, 24), Qt::AlignCenter,
                   q(p.name + " [" + p.unit + "], " + std::to_string(p.n) + " samples; count per bin"));
  if (p.n > 0) {
    const struct { const char* label; double v; QColor c; } marks[] = {
        {"p50", p.p50, QColor(44, 160, 44)}, {"p95", p.p95, QColor(214, 39, 40)},
        {"p99", p.p99, QColor(148, 103, 189)}};
    int row = 0;
    for (const auto& m : marks) {
      painter.setPen(QPen(m.c, 2.5, Qt::DashLine));
      painter.drawLine(QPointF(px(m.v), top), QPointF(px(m.v), bottom));
      painter.setPen(m.c);
      painter.drawText(QRectF(left + 10, top + 6 + 22 * row, 400, 22), Qt::AlignLeft,
                       q(std::string(m.label) + " = " + num(m.v) + " " + p.unit));
      ++row;
    }
  }
  painter.end();
  return img;
}

}  // namespace

const std::vector<std::string>& ensemble_histogram_quantities() {
  static const std::vector<std::string> names = {"vm_peak", "M_base", "energy_at_wall",
                                                 "height_at_wall"};
  return names;
}

std::vector<std::string> write_ensemble_histograms(const std::string& dir,
                                                   const EnsembleReportInputs& in) {
  std::vector<std::string> out;
  for (const auto& name : ensemble_histogram_quantities()) {
    const EnsemblePercentiles* p = find_stats(*in.result, name);
    if (!p) continue;
    std::string what;
    for (const auto& e : ensemble_quantities())
      if (e.name == name) what = e.what;
    const std::string path =
        (std::filesystem::path(dir) / ("ensemble_hist_" + name + ".png")).string();
    if (!histogram_image(*p, what).save(q(path), "PNG"))
      throw std::runtime_error("cannot write " + path);
    out.push_back(path);
  }
  return out;
}

namespace {

// A PDF written top to bottom: text, tables and images, each on a new page when the page is
// full.
class PdfFlow {
 public:
  PdfFlow(QPdfWriter& writer, QPainter& painter)
      : writer_(writer), painter_(painter), width_(writer.width()), height_(writer.height()) {}

  // A new page when h more does not fit on this one.
  void room(double h) {
    if (y_ + h > height_) {
      writer_.newPage();
      y_ = 0;
    }
  }

  void new_page() {
    writer_.newPage();
    y_ = 0;
  }

  // A paragraph in DejaVu Sans of `size` points, wrapped to the page's width.
  void text(const std::string& s, int size, bool bold = false) {
    QFont f("DejaVu Sans", size, bold ? QFont::Bold : QFont::Normal);
    painter_.setFont(f);
    const QRectF used = painter_.boundingRect(QRectF(0, 0, width_, 10000), Qt::TextWordWrap, q(s));
    room(used.height() + 4);
    painter_.drawText(QRectF(0, y_, width_, used.height() + 2), Qt::TextWordWrap | Qt::AlignLeft,
                      q(s));
    y_ += used.height() + 6;
  }

  // A table, its first row the header (bold), each column `widths` of the page's width, a grey
  // rule under each row.
  void table(const std::vector<std::vector<std::string>>& rows,
             const std::vector<double>& widths) {
    painter_.setFont(QFont("DejaVu Sans", 7));
    for (std::size_t k = 0; k < rows.size(); ++k) {
      painter_.setFont(QFont("DejaVu Sans", 7, k == 0 ? QFont::Bold : QFont::Normal));
      double h = 0;
      for (std::size_t c = 0; c < rows[k].size(); ++c)
        h = std::max(h, painter_.boundingRect(QRectF(0, 0, widths[c] * width_ - 6, 1000),
                                              Qt::TextWordWrap, q(rows[k][c])).height());
      room(h + 4);
      double x = 0;
      for (std::size_t c = 0; c < rows[k].size(); ++c) {
        painter_.drawText(QRectF(x, y_, widths[c] * width_ - 6, h + 2), Qt::TextWordWrap,
                          q(rows[k][c]));
        x += widths[c] * width_;
      }
      y_ += h + 4;
      painter_.setPen(QPen(QColor(200, 200, 200), 1));
      painter_.drawLine(QPointF(0, y_ - 2), QPointF(width_, y_ - 2));
      painter_.setPen(Qt::black);
    }
    y_ += 8;
  }

  // An image over the page's width.
  void image(const QImage& img) {
    const double h = width_ * img.height() / img.width();
    room(h + 10);
    painter_.drawImage(QRectF(0, y_, width_, h), img);
    y_ += h + 10;
  }

 private:
  QPdfWriter& writer_;
  QPainter& painter_;
  const double width_, height_;
  double y_ = 0;
};

// The title, the settings and the varied keys.
void write_ensemble_settings(PdfFlow& pdf, const EnsembleReportInputs& in) {
  const EnsembleOptions& o = *in.options;
  const EnsembleResult& r = *in.result;
  pdf.text("impactwall ensemble: " + std::filesystem::path(o.scene_path).filename().string(), 14,
           true);
  pdf.text(in.program_version + ", " + in.date, 8);
  std::string settings = "Scene " + o.scene_path + "; " + std::to_string(o.samples) +
                         " samples, seed " + std::to_string(o.seed) + "; " +
                         std::to_string(r.ok) + " finished, " + std::to_string(r.failed) +
                         " failed, " + std::to_string(r.cancelled) + " not finished.";
  for (const auto& s : o.overrides) settings += " --set " + s + ";";
  pdf.text(settings, 9);
  pdf.text("Varied keys (each sample's values from a generator seeded by the seed and the sample "
           "index only, applied like --set):", 9);
  for (const auto& v : o.variables) pdf.text("    " + v.key + " = " + v.text, 9);
}

// The percentiles' table.
void write_ensemble_percentiles(PdfFlow& pdf, const EnsembleResult& r) {
  pdf.text("Percentiles over the finished samples", 11, true);
  pdf.text("Nearest rank: the value of rank ceil(p/100 n) among the n values sorted ascending "
           "(Hyndman and Fan 1996, definition 1), so each percentile is one sample's value.", 8);
  std::vector<std::vector<std::string>> rows = {
      {"quantity", "unit", "n", "p50", "p90", "p95", "p99", "max"}};
  for (const auto& p : r.stats)
    rows.push_back({p.name, p.unit, std::to_string(p.n), num(p.p50), num(p.p90), num(p.p95),
                    num(p.p99), num(p.max)});
  pdf.table(rows, {0.22, 0.08, 0.06, 0.11, 0.11, 0.11, 0.11, 0.11});
}

// The design code's checks on the 95th-percentile actions (or why there are none).
void write_ensemble_design(PdfFlow& pdf, const EnsembleResult& r) {
  pdf.text("Design check on the 95th-percentile actions", 11, true);
  if (!r.design) {
    pdf.text(r.design_note, 9);
    return;
  }
  const DesignOutcome& d = *r.design;
  pdf.text(d.code_name + ": " + (d.pass ? "PASS" : "FAIL") + " (governing: " + d.governing +
               ", utilization " + num(d.governing_utilization, "%.3g") + ")", 10, true);
  pdf.text("Actions: " + r.design_note + ".", 8);
  std::vector<std::vector<std::string>> checks = {
      {"check", "demand", "capacity", "unit", "u", "verdict", "clause / note"}};
  for (const auto& c : d.checks)
    checks.push_back({c.name, num(c.demand), num(c.capacity), c.unit,
                      num(c.utilization, "%.3g"), c.pass ? "ok" : "FAIL",
                      c.clause + (c.unconfirmed ? " [UNCONFIRMED default]" : "") +
                          (c.note.empty() ? "" : "; " + c.note)});
  pdf.table(checks, {0.17, 0.1, 0.1, 0.06, 0.07, 0.07, 0.43});
}

// The histograms, on a new page, two to a page.
void write_histogram_pages(PdfFlow& pdf, const EnsembleResult& r) {
  pdf.new_page();
  pdf.text("Histograms", 11, true);
  for (const auto& name : ensemble_histogram_quantities()) {
    const EnsemblePercentiles* p = find_stats(r, name);
    if (!p) continue;
    std::string what;
    for (const auto& e : ensemble_quantities())
      if (e.name == name) what = e.what;
    pdf.image(histogram_image(*p, what));
  }
}

}  // namespace

void write_ensemble_pdf(const std::string& path, const EnsembleReportInputs& in) {
  ensure_gui();
  QPdfWriter writer(q(path));
  writer.setPageSize(QPageSize(QPageSize::A4));
  writer.setResolution(150);
  writer.setPageMargins(QMarginsF(15, 15, 15, 15), QPageLayout::Millimeter);
  writer.setTitle("impactwall ensemble");
  QPainter painter;
  if (!painter.begin(&writer)) throw std::runtime_error("cannot write " + path);
  PdfFlow pdf(writer, painter);
  write_ensemble_settings(pdf, in);
  write_ensemble_percentiles(pdf, *in.result);
  write_ensemble_design(pdf, *in.result);
  write_histogram_pages(pdf, *in.result);
  painter.end();
}

}  // namespace iw

#include "reports/study_plot.h"
#include "reports/qt_paint.h"

#include <QColor>
#include <QFont>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPen>
#include <QPointF>
#include <QString>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <stdexcept>

namespace iw {

namespace {

QColor series_colour(std::size_t k) {
  static const QColor colours[] = {QColor(31, 119, 180), QColor(214, 39, 40),  QColor(44, 160, 44),
                                   QColor(255, 127, 14), QColor(148, 103, 189), QColor(140, 86, 75),
                                   QColor(227, 119, 194), QColor(127, 127, 127), QColor(188, 189, 34),
                                   QColor(23, 190, 207)};
  return colours[k % (sizeof colours / sizeof colours[0])];
}

/// Decades [lo, hi] covering the positive values, at least one decade wide.
void decades(const std::vector<double>& v, int* lo, int* hi) {
  double a = HUGE_VAL, b = -HUGE_VAL;
  for (double x : v)
    if (x > 0 && std::isfinite(x)) a = std::min(a, x), b = std::max(b, x);
  if (!(a <= b)) a = b = 1.0;
  *lo = static_cast<int>(std::floor(std::log10(a)));
  *hi = static_cast<int>(std::ceil(std::log10(b)));
  if (*hi <= *lo) *hi = *lo + 1;
}

QString decade_label(int e) {
  if (e >= -2 && e <= 3) return QString::number(std::pow(10.0, e), 'g', 6);
  return QString("1e%1").arg(e);
}

}  // namespace

namespace {

/// The plot's frame: the image's size, the axes' box and decades, and the maps from the data
/// (log-log) to pixels.
struct PlotFrame {
  int w = 1200, h = 800;
  double left = 110, right = 1200 - 300, top = 70, bottom = 800 - 90;
  int x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  double px(double x) const { return left + (std::log10(x) - x0) / (x1 - x0) * (right - left); }
  double py(double y) const { return bottom - (std::log10(y) - y0) / (y1 - y0) * (bottom - top); }
};

/// The title, the grid (decades and the 2..9 minor lines) with its labels, the box and the
/// axis titles.
void draw_axes(QPainter& p, QFont& font, const PlotFrame& f, const std::string& title) {
  font.setPixelSize(18);
  p.setFont(font);
  p.setPen(Qt::black);
  p.drawText(QRectF(0, 10, f.w, 40), Qt::AlignCenter, QString::fromStdString(title));

  font.setPixelSize(15);
  p.setFont(font);
  for (int e = f.x0; e <= f.x1; ++e) {
    for (int m = 1; m <= 9 && (e < f.x1 || m == 1); ++m) {
      const double x = f.px(m * std::pow(10.0, e));
      p.setPen(QPen(QColor(m == 1 ? 190 : 230, m == 1 ? 190 : 230, m == 1 ? 190 : 230), 1));
      p.drawLine(QPointF(x, f.top), QPointF(x, f.bottom));
    }
    p.setPen(Qt::black);
    p.drawText(QRectF(f.px(std::pow(10.0, e)) - 50, f.bottom + 6, 100, 22), Qt::AlignHCenter,
               decade_label(e));
  }
  for (int e = f.y0; e <= f.y1; ++e) {
    for (int m = 1; m <= 9 && (e < f.y1 || m == 1); ++m) {
      const double y = f.py(m * std::pow(10.0, e));
      p.setPen(QPen(QColor(m == 1 ? 190 : 230, m == 1 ? 190 : 230, m == 1 ? 190 : 230), 1));
      p.drawLine(QPointF(f.left, y), QPointF(f.right, y));
    }
    p.setPen(Qt::black);
    p.drawText(QRectF(0, f.py(std::pow(10.0, e)) - 11, f.left - 10, 22),
               Qt::AlignRight | Qt::AlignVCenter, QString("1e%1").arg(e));
  }
  p.setPen(QPen(Qt::black, 1.5));
  p.drawRect(QRectF(f.left, f.top, f.right - f.left, f.bottom - f.top));
  p.drawText(QRectF(f.left, f.h - 50, f.right - f.left, 24), Qt::AlignCenter, "wall time [s]");
  p.save();
  p.translate(28, (f.top + f.bottom) / 2);
  p.rotate(-90);
  p.drawText(QRectF(-200, -12, 400, 24), Qt::AlignCenter, "relative error [-]");
  p.restore();
}

/// Series k: its markers joined in order of wall time, labelled by variant, and its line of
/// the legend on the right.
void draw_series(QPainter& p, QFont& font, const PlotFrame& f, const StudyPlotSeries& s,
                 std::size_t k) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
    if (s.x[i] > 0 && s.y[i] > 0 && std::isfinite(s.y[i])) idx.push_back(i);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
  const QColor c = series_colour(k);
  p.setPen(QPen(c, 2));
  for (std::size_t j = 1; j < idx.size(); ++j)
    p.drawLine(QPointF(f.px(s.x[idx[j - 1]]), f.py(s.y[idx[j - 1]])),
               QPointF(f.px(s.x[idx[j]]), f.py(s.y[idx[j]])));
  p.setBrush(c);
  for (std::size_t i : idx) p.drawEllipse(QPointF(f.px(s.x[i]), f.py(s.y[i])), 5, 5);
  p.setBrush(Qt::NoBrush);
  font.setPixelSize(12);
  p.setFont(font);
  for (std::size_t i : idx)
    if (i < s.labels.size())
      p.drawText(QPointF(f.px(s.x[i]) + 7, f.py(s.y[i]) - 6), QString::fromStdString(s.labels[i]));
  font.setPixelSize(15);
  p.setFont(font);
  const double ly = f.top + 10 + 26 * static_cast<double>(k);
  p.drawLine(QPointF(f.right + 20, ly + 11), QPointF(f.right + 50, ly + 11));
  p.setPen(Qt::black);
  const QString name = QString::fromStdString(s.name);
  p.drawText(QRectF(f.right + 58, ly, f.w - f.right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
             p.fontMetrics().elidedText(name, Qt::ElideMiddle,
                                        static_cast<int>(f.w - f.right - 64)));
}

}  // namespace

void write_study_plot(const std::string& path, const std::string& title,
                      const std::vector<StudyPlotSeries>& series) {
  ensure_gui();
  PlotFrame f;
  QImage img(f.w, f.h, QImage::Format_ARGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  p.setRenderHint(QPainter::Antialiasing);

  std::vector<double> xs, ys;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0) xs.push_back(s.x[i]), ys.push_back(s.y[i]);
  decades(xs, &f.x0, &f.x1);
  decades(ys, &f.y0, &f.y1);

  QFont font("Sans");
  draw_axes(p, font, f, title);
  for (std::size_t k = 0; k < series.size(); ++k) draw_series(p, font, f, series[k], k);
  font.setPixelSize(12);
  p.setFont(font);
  p.setPen(Qt::darkGray);
  p.drawText(QRectF(f.right + 20, f.bottom - 60, f.w - f.right - 24, 60),
             Qt::AlignLeft | Qt::TextWordWrap,
             "points labelled by variant; error 0 (the reference itself) cannot be drawn on log "
             "axes");
  if (xs.empty()) {
    p.setPen(Qt::black);
    p.drawText(QRectF(f.left, f.top, f.right - f.left, f.bottom - f.top), Qt::AlignCenter,
               "no positive errors to draw");
  }
  p.end();
  if (!img.save(QString::fromStdString(path), "PNG"))
    throw std::runtime_error("cannot write " + path);
}

}  // namespace iw

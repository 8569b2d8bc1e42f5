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

void write_study_plot(const std::string& path, const std::string& title,
                      const std::vector<StudyPlotSeries>& series) {
  ensure_gui();
  const int w = 1200, h = 800;
  QImage img(w, h, QImage::Format_ARGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  p.setRenderHint(QPainter::Antialiasing);

  std::vector<double> xs, ys;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0) xs.push_back(s.x[i]), ys.push_back(s.y[i]);
  int x0, x1, y0, y1;
  decades(xs, &x0, &x1);
  decades(ys, &y0, &y1);

  const double left = 110, right = w - 300, top = 70, bottom = h - 90;
  auto px = [&](double x) { return left + (std::log10(x) - x0) / (x1 - x0) * (right - left); };
  auto py = [&](double y) { return bottom - (std::log10(y) - y0) / (y1 - y0) * (bottom - top); };

  QFont font("Sans");
  font.setPixelSize(18);
  p.setFont(font);
  p.setPen(Qt::black);
  p.drawText(QRectF(0, 10, w, 40), Qt::AlignCenter, QString::fromStdString(title));

  // Grid: decades and the 2..9 minor lines.
  font.setPixelSize(15);
  p.setFont(font);
  for (int e = x0; e <= x1; ++e) {
    for (int m = 1; m <= 9 && (e < x1 || m == 1); ++m) {
      const double x = px(m * std::pow(10.0, e));
      p.setPen(QPen(QColor(m == 1 ? 190 : 230, m == 1 ? 190 : 230, m == 1 ? 190 : 230), 1));
      p.drawLine(QPointF(x, top), QPointF(x, bottom));
    }
    p.setPen(Qt::black);
    p.drawText(QRectF(px(std::pow(10.0, e)) - 50, bottom + 6, 100, 22), Qt::AlignHCenter,
               decade_label(e));
  }
  for (int e = y0; e <= y1; ++e) {
    for (int m = 1; m <= 9 && (e < y1 || m == 1); ++m) {
      const double y = py(m * std::pow(10.0, e));
      p.setPen(QPen(QColor(m == 1 ? 190 : 230, m == 1 ? 190 : 230, m == 1 ? 190 : 230), 1));
      p.drawLine(QPointF(left, y), QPointF(right, y));
    }
    p.setPen(Qt::black);
    p.drawText(QRectF(0, py(std::pow(10.0, e)) - 11, left - 10, 22),
               Qt::AlignRight | Qt::AlignVCenter, QString("1e%1").arg(e));
  }
  p.setPen(QPen(Qt::black, 1.5));
  p.drawRect(QRectF(left, top, right - left, bottom - top));
  p.drawText(QRectF(left, h - 50, right - left, 24), Qt::AlignCenter, "wall time [s]");
  p.save();
  p.translate(28, (top + bottom) / 2);
  p.rotate(-90);
  p.drawText(QRectF(-200, -12, 400, 24), Qt::AlignCenter, "relative error [-]");
  p.restore();

  // Series: markers joined in order of wall time; legend on the right.
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
      if (s.x[i] > 0 && s.y[i] > 0 && std::isfinite(s.y[i])) idx.push_back(i);
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return s.x[a] < s.x[b]; });
    const QColor c = series_colour(k);
    p.setPen(QPen(c, 2));
    for (std::size_t j = 1; j < idx.size(); ++j)
      p.drawLine(QPointF(px(s.x[idx[j - 1]]), py(s.y[idx[j - 1]])),
                 QPointF(px(s.x[idx[j]]), py(s.y[idx[j]])));
    p.setBrush(c);
    for (std::size_t i : idx) p.drawEllipse(QPointF(px(s.x[i]), py(s.y[i])), 5, 5);
    p.setBrush(Qt::NoBrush);
    font.setPixelSize(12);
    p.setFont(font);
    for (std::size_t i : idx)
      if (i < s.labels.size())
        p.drawText(QPointF(px(s.x[i]) + 7, py(s.y[i]) - 6), QString::fromStdString(s.labels[i]));
    font.setPixelSize(15);
    p.setFont(font);
    const double ly = top + 10 + 26 * static_cast<double>(k);
    p.drawLine(QPointF(right + 20, ly + 11), QPointF(right + 50, ly + 11));
    p.setPen(Qt::black);
    const QString name = QString::fromStdString(s.name);
    p.drawText(QRectF(right + 58, ly, w - right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
               p.fontMetrics().elidedText(name, Qt::ElideMiddle, static_cast<int>(w - right - 64)));
  }
  font.setPixelSize(12);
  p.setFont(font);
  p.setPen(Qt::darkGray);
  p.drawText(QRectF(right + 20, bottom - 60, w - right - 24, 60), Qt::AlignLeft | Qt::TextWordWrap,
             "points labelled by variant; error 0 (the reference itself) cannot be drawn on log "
             "axes");
  if (xs.empty()) {
    p.setPen(Qt::black);
    p.drawText(QRectF(left, top, right - left, bottom - top), Qt::AlignCenter,
               "no positive errors to draw");
  }
  p.end();
  if (!img.save(QString::fromStdString(path), "PNG"))
    throw std::runtime_error("cannot write " + path);
}

}  // namespace iw

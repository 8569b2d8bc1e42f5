// The input pages of the wizard: project and code, site, rocks, wall, accuracy.
#include "app/gui/wizard.h"

#include "core/io/scene_writer.h"
#include "workflows/pipeline.h"

#include <QBoxLayout>
#include <QButtonGroup>
#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QPushButton>
#include <QRadioButton>
#include <QSignalBlocker>
#include <QTableWidget>
#include <QTimer>
#include <QToolButton>

#include <chrono>
#include <cmath>
#include <numbers>

namespace iw::gui {

namespace {

std::string num(double v) { return display_number(v); }
std::string quoted(const std::string& s) { return toml_string(s); }

QGroupBox* group(const QString& title, QWidget* parent, QFormLayout** form) {
  auto* g = new QGroupBox(title, parent);
  *form = new QFormLayout(g);
  return g;
}

const std::vector<std::pair<QString, QString>> kRestitutionNormal = {
    {"0.5", "paper (rock on concrete and rock, section 5.2)"},
    {"0.35", "rock on soft soil or scree"},
    {"0.6", "hard rock on hard rock"},
};
const std::vector<std::pair<QString, QString>> kRestitutionTangential = {
    {"0.9", "paper"},
    {"0.8", "rough surfaces"},
};
const std::vector<std::pair<QString, QString>> kFriction = {
    {"0.8", "paper"},
    {"0.6", "rock on rock, typical"},
    {"0.5", "rock on concrete"},
};
const std::vector<std::pair<QString, QString>> kDensity = {
    {"2600", "paper (granite, gneiss)"},
    {"2700", "limestone, basalt"},
    {"2400", "sandstone"},
};

const std::vector<std::pair<QString, QString>> kTargetFraction = {
    {"0.5", "loose deposit"},
    {"0.6", "typical talus deposit"},
    {"0.3", "sparse (a few scattered blocks)"},
};

/// Grading curves to start from (cumulative fraction of the rocks, by count, at most each radius).
struct TypicalGrading {
  QString name;
  std::vector<double> radius, passing;
};
const std::vector<TypicalGrading> kGradings = {
    {QStringLiteral("the paper's range, uniform (0.05 to 0.15 m)"), {0.05, 0.15}, {0.0, 1.0}},
    {QStringLiteral("well graded, mostly small (0.05 to 0.3 m)"), {0.05, 0.1, 0.2, 0.3}, {0.0, 0.6, 0.9, 1.0}},
    {QStringLiteral("narrow around 0.15 m (0.1 to 0.2 m)"), {0.1, 0.13, 0.17, 0.2}, {0.0, 0.2, 0.8, 1.0}},
    {QStringLiteral("coarse blocks (0.2 to 0.5 m)"), {0.2, 0.3, 0.5}, {0.0, 0.5, 1.0}},
};

/// Area of a simple polygon (shoelace).
double polygon_area(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& q = p[(i + 1) % p.size()];
    a += p[i].x() * q.y() - q.x() * p[i].y();
  }
  return 0.5 * std::abs(a);
}

/// Mean r^2 of the source's distribution (radius uniform between the grading's points).
double mean_r2(const RockSourceSpec& s) {
  auto seg = [](double a, double b) { return (a * a + a * b + b * b) / 3.0; };
  if (s.grading_radius.empty()) return seg(s.r_min, s.r_max);
  double m = s.grading_passing[0] * s.grading_radius[0] * s.grading_radius[0];
  for (std::size_t i = 1; i < s.grading_radius.size(); ++i)
    m += (s.grading_passing[i] - s.grading_passing[i - 1]) * seg(s.grading_radius[i - 1], s.grading_radius[i]);
  return m;
}

}  // namespace

// ---------------------------------------------------------------------------------- project

ProjectPage::ProjectPage(DesignWizard* w)
    : FormPage(w, kProjectPage, tr("Project and design code"),
               tr("Name the design and choose the code its checks follow. Every field is checked "
                  "as you type, with the same messages as impactwall design.")) {
  auto* layout = new QVBoxLayout(this);
  QFormLayout* f = nullptr;
  auto* project = group(tr("Project"), this, &f);
  f->addRow(tr("Title"), line("title", [](const Scene& s) { return s.title; }));
  f->addRow(tr("Service life [years]"), line("design.service_life", [](const Scene& s) {
              return num(s.design.service_life_years);
            }));
  layout->addWidget(project);

  auto* code = group(tr("Design code"), this, &f);
  code_ = choice("design.code",
                 {{tr("NBR 11682 (Brazil, slope stability)"), quoted("nbr11682")},
                  {tr("UNI 11211-4 (Italy, rockfall protection)"), quoted("uni11211-4")}},
                 [](const Scene& s) { return quoted(s.design.code); });
  f->addRow(tr("Code"), code_);
  const std::vector<std::pair<QString, std::string>> risks = {
      {tr("high"), quoted("high")}, {tr("medium"), quoted("medium")}, {tr("low"), quoted("low")}};
  f->addRow(tr("Risk to life"),
            choice("design.risk_life", risks, [](const Scene& s) { return quoted(s.design.risk_life); }));
  f->addRow(tr("Risk to property"), choice("design.risk_property", risks, [](const Scene& s) {
              return quoted(s.design.risk_property);
            }));
  layout->addWidget(code);

  QFormLayout* u = nullptr;
  auto* uni = group(tr("UNI 11211-4 design block (used with UNI only)"), this, &u);
  u->addRow(tr("Block volume [m3] (0: not checked)"),
            line("design.block_volume", [](const Scene& s) { return num(s.design.block_volume); }, "m3"));
  u->addRow(tr("Unit weight [N/m3]"),
            line("design.unit_weight", [](const Scene& s) { return num(s.design.unit_weight); }, "N/m3"));
  u->addRow(tr("Energy capacity of the wall [J] (0: not checked)"),
            line("design.energy_capacity", [](const Scene& s) { return num(s.design.energy_capacity); }, "J"));
  uni_ = uni;
  layout->addWidget(uni);
  layout->addStretch();
  add_error_label(layout);
  refresh();
}

void ProjectPage::refresh() { uni_->setEnabled(form().scene().design.code == "uni11211-4"); }

// ------------------------------------------------------------------------------------- site

SitePage::SitePage(DesignWizard* w)
    : FormPage(w, kSitePage, tr("Site"),
               tr("The slope profile and the ground as one rigid polyline, from uphill to beyond "
                  "the wall; the accumulation zone is the ground between the slope's toe and the "
                  "wall (shaded).")) {
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout;
  auto* profile = new QGroupBox(tr("Slope profile (points of the ground line)"), this);
  auto* pl = new QVBoxLayout(profile);
  pl->addWidget(points("dem.boundaries[0].points",
                       [](const Scene& s) { return s.dem.boundaries[0].points; }));
  left->addWidget(profile);
  QFormLayout* f = nullptr;
  auto* ground = group(tr("Ground surface (against the rocks)"), this, &f);
  f->addRow(tr("Normal restitution e_n"),
            with_typical(line("dem.boundaries[0].e_n",
                              [](const Scene& s) { return num(s.dem.boundaries[0].e_n); }),
                         kRestitutionNormal));
  f->addRow(tr("Tangential restitution e_t"),
            with_typical(line("dem.boundaries[0].e_t",
                              [](const Scene& s) { return num(s.dem.boundaries[0].e_t); }),
                         kRestitutionTangential));
  f->addRow(tr("Friction mu"),
            with_typical(line("dem.boundaries[0].mu",
                              [](const Scene& s) { return num(s.dem.boundaries[0].mu); }),
                         kFriction));
  left->addWidget(ground);
  auto* zone = group(tr("Accumulation zone"), this, &f);
  f->addRow(tr("Design volume to hold [m3/m] (0: not checked)"),
            line("design.design_volume", [](const Scene& s) { return num(s.design.design_volume); }, "m3/m"));
  f->addRow(tr("Storage factor (NBR 11682)"),
            line("design.storage_factor", [](const Scene& s) { return num(s.design.storage_factor); }));
  zone_ = new QLabel(this);
  zone_->setWordWrap(true);
  f->addRow(zone_);
  left->addWidget(zone);
  add_error_label(left);
  layout->addLayout(left, 2);
  view_ = new SceneView(this);
  view_->setObjectName(QStringLiteral("site.view"));
  view_->set_highlight(0);
  layout->addWidget(view_, 3);
  refresh();
}

void SitePage::refresh() {
  const Scene& s = form().scene();
  view_->set_scene(s);
  const auto& pts = s.dem.boundaries[0].points;
  const double xw = s.bodies[0].geometry.origin.x(), yw = s.bodies[0].geometry.origin.y();
  double toe = std::nan("");
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    if (pts[i].x() < xw && pts[i].y() > yw + 1e-9 && pts[i + 1].x() <= xw) toe = pts[i + 1].x();
  zone_->setText(std::isnan(toe) ? tr("No slope toe found uphill of the wall.")
                                 : tr("From the slope's toe at x = %1 m to the wall at x = %2 m: "
                                      "%3 m long.")
                                       .arg(toe).arg(xw).arg(xw - toe));
}

// ------------------------------------------------------------------------------------ rocks

RocksPage::RocksPage(DesignWizard* w)
    : FormPage(w, kRocksPage, tr("Rocks"),
               tr("The blocks that fall: packed in the source zone before the run (gravity "
                  "deposit: exactly the given count, or up to the given solid fraction of the zone), "
                  "their sizes, their material and their contacts.")) {
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout;
  left->addWidget(blocks_group());
  left->addWidget(rock_material_group());
  left->addWidget(wall_contact_group());
  add_error_label(left);
  layout->addLayout(left, 2);
  layout->addLayout(source_column(), 3);

  timer_ = new QTimer(this);
  timer_->setSingleShot(true);
  timer_->setInterval(300);
  connect(timer_, &QTimer::timeout, this, &RocksPage::pack_now);
  show_kind();
  pack_now();
}

QGroupBox* RocksPage::blocks_group() {
  QFormLayout* f = nullptr;
  auto* rocks = group(tr("Blocks"), this, &f);
  blocks_ = f;
  amount_ = new QComboBox(this);
  amount_->setObjectName(QStringLiteral("rocks.amount"));
  amount_->addItem(tr("a rock count"), QStringLiteral("count"));
  amount_->addItem(tr("a volume (packed fraction of the zone)"), QStringLiteral("volume"));
  f->addRow(tr("Give"), amount_);
  count_row_ = line("dem.sources[0].count",
                    [](const Scene& s) { return std::to_string(s.dem.sources[0].count); });
  f->addRow(tr("Count"), count_row_);
  fraction_row_ = with_typical(
      line("dem.sources[0].target_fraction",
           [](const Scene& s) { return num(s.dem.sources[0].target_fraction); }),
      kTargetFraction);
  f->addRow(tr("Solid fraction of the zone"), fraction_row_);
  volume_ = new QLabel(this);
  volume_->setObjectName(QStringLiteral("rocks.volume"));
  volume_->setWordWrap(true);
  f->addRow(volume_);
  sizes_ = new QComboBox(this);
  sizes_->setObjectName(QStringLiteral("rocks.sizes"));
  sizes_->addItem(tr("a uniform radius range"), QStringLiteral("uniform"));
  sizes_->addItem(tr("a grading curve"), QStringLiteral("grading"));
  f->addRow(tr("Sizes by"), sizes_);
  auto [rmin, rmax] = pair("dem.sources[0].radius", [](const Scene& s) {
    return Eigen::Vector2d(s.dem.sources[0].r_min, s.dem.sources[0].r_max);
  });
  auto* radii = new QWidget(this);
  auto* rl = new QHBoxLayout(radii);
  rl->setContentsMargins(0, 0, 0, 0);
  rl->addWidget(rmin);
  rl->addWidget(new QLabel(tr("to"), radii));
  rl->addWidget(rmax);
  radius_row_ = radii;
  f->addRow(tr("Radius range [m]"), radii);
  f->addRow(grading_editor());
  f->addRow(tr("Packing seed"), line("dem.sources[0].seed",
                                     [](const Scene& s) { return std::to_string(s.dem.sources[0].seed); }));
  connect(amount_, &QComboBox::currentIndexChanged, this, &RocksPage::kind_changed);
  connect(sizes_, &QComboBox::currentIndexChanged, this, &RocksPage::kind_changed);
  return rocks;
}

QWidget* RocksPage::grading_editor() {
  // The grading: radius [m] against the cumulative fraction of rocks at most that radius.
  grading_row_ = new QWidget(this);
  auto* gl = new QHBoxLayout(grading_row_);
  gl->setContentsMargins(0, 0, 0, 0);
  auto* gtable = new QVBoxLayout;
  gtable->addWidget(points(
      "dem.sources[0].grading",
      [](const Scene& s) {
        std::vector<Eigen::Vector2d> rows;
        const RockSourceSpec& src = s.dem.sources[0];
        for (std::size_t i = 0; i < src.grading_radius.size() && i < src.grading_passing.size(); ++i)
          rows.emplace_back(src.grading_radius[i], src.grading_passing[i]);
        return rows;
      },
      &grading_, {tr("radius [m]"), tr("passing")},
      [](const std::vector<std::pair<std::string, std::string>>& rows) {
        std::string r = "{ radius = [", p = "], passing = [";
        for (std::size_t i = 0; i < rows.size(); ++i) {
          r.append(i ? ", " : "").append(toml_value_text(rows[i].first));
          p.append(i ? ", " : "").append(toml_value_text(rows[i].second));
        }
        return r + p + "] }";
      }));
  auto* typical = new QToolButton(grading_row_);
  typical->setText(tr("typical curves"));
  typical->setObjectName(QStringLiteral("dem.sources[0].grading.typical"));
  typical->setPopupMode(QToolButton::InstantPopup);
  auto* menu = new QMenu(typical);
  for (const TypicalGrading& g : kGradings) {
    QAction* a = menu->addAction(g.name);
    connect(a, &QAction::triggered, this, [this, g]() {
      std::string r = "{ radius = [", p = "], passing = [";
      for (std::size_t i = 0; i < g.radius.size(); ++i) {
        r.append(i ? ", " : "").append(num(g.radius[i]));
        p.append(i ? ", " : "").append(num(g.passing[i]));
      }
      form().set_field("dem.sources[0].grading", r + p + "] }");
      reload_key("dem.sources[0].grading");
    });
  }
  typical->setMenu(menu);
  gtable->addWidget(typical);
  gl->addLayout(gtable, 1);
  curve_ = new PlotWidget(grading_row_);
  curve_->setObjectName(QStringLiteral("rocks.grading_curve"));
  curve_->set_labels(tr("radius [m]"), tr("passing"));
  curve_->setMinimumSize(220, 150);
  gl->addWidget(curve_, 1);
  grading_row_->setMinimumHeight(190);
  return grading_row_;
}

QGroupBox* RocksPage::rock_material_group() {
  QFormLayout* f = nullptr;
  auto* mat = group(tr("Rock material"), this, &f);
  f->addRow(tr("Density [kg/m3]"),
            with_typical(line("dem.materials[0].rho",
                              [](const Scene& s) { return num(s.dem.materials[0].rho); }, "kg/m3"),
                         kDensity));
  f->addRow(tr("Normal restitution e_n"),
            with_typical(line("dem.materials[0].e_n",
                              [](const Scene& s) { return num(s.dem.materials[0].e_n); }),
                         kRestitutionNormal));
  f->addRow(tr("Tangential restitution e_t"),
            with_typical(line("dem.materials[0].e_t",
                              [](const Scene& s) { return num(s.dem.materials[0].e_t); }),
                         kRestitutionTangential));
  f->addRow(tr("Friction mu"),
            with_typical(line("dem.materials[0].mu",
                              [](const Scene& s) { return num(s.dem.materials[0].mu); }),
                         kFriction));
  return mat;
}

QGroupBox* RocksPage::wall_contact_group() {
  QFormLayout* f = nullptr;
  auto* wall = group(tr("Rock against the wall's concrete"), this, &f);
  f->addRow(tr("Normal restitution e_n"),
            with_typical(line("coupling.e_n", [](const Scene& s) { return num(s.coupling.e_n); }),
                         kRestitutionNormal));
  f->addRow(tr("Tangential restitution e_t"),
            with_typical(line("coupling.e_t", [](const Scene& s) { return num(s.coupling.e_t); }),
                         kRestitutionTangential));
  f->addRow(tr("Friction mu"),
            with_typical(line("coupling.mu", [](const Scene& s) { return num(s.coupling.mu); }),
                         kFriction));
  return wall;
}

QVBoxLayout* RocksPage::source_column() {
  auto* right = new QVBoxLayout;
  auto* zone = new QGroupBox(tr("Source zone (polygon)"), this);
  auto* zl = new QVBoxLayout(zone);
  zl->addWidget(points("dem.sources[0].polygon", [](const Scene& s) { return s.dem.sources[0].polygon; }));
  zone->setMaximumHeight(210);
  right->addWidget(zone);
  view_ = new SceneView(this);
  view_->setObjectName(QStringLiteral("rocks.view"));
  view_->set_highlight(1);
  right->addWidget(view_, 1);
  info_ = new QLabel(this);
  info_->setObjectName(QStringLiteral("rocks.info"));
  info_->setWordWrap(true);
  right->addWidget(info_);
  return right;
}

void RocksPage::kind_changed() {
  if (loading()) return;
  const bool volume = amount_->currentData().toString() == QStringLiteral("volume");
  const bool grading = sizes_->currentData().toString() == QStringLiteral("grading");
  form().set_source_kind(volume, grading, packed_);
  for (const char* k : {"dem.sources[0].count", "dem.sources[0].target_fraction",
                        "dem.sources[0].radius", "dem.sources[0].grading"})
    reload_key(k);
  show_kind();
}

void RocksPage::show_kind() {
  const bool volume = form().source_volume(), grading = form().source_grading();
  const QSignalBlocker b1(amount_), b2(sizes_);
  amount_->setCurrentIndex(volume ? 1 : 0);
  sizes_->setCurrentIndex(grading ? 1 : 0);
  blocks_->setRowVisible(count_row_, !volume);
  blocks_->setRowVisible(fraction_row_, volume);
  blocks_->setRowVisible(volume_, volume);
  blocks_->setRowVisible(radius_row_, !grading);
  blocks_->setRowVisible(grading_row_, grading);
  const RockSourceSpec& src = form().scene().dem.sources[0];
  curve_->clear();
  if (grading && !src.grading_radius.empty())
    curve_->add_series(tr("passing"), src.grading_radius, src.grading_passing);
  const double area = polygon_area(src.polygon);
  volume_->setText(tr("Target volume: %1 of the zone's %2 m2 = %3 m3 per m of wall.")
                       .arg(src.target_fraction, 0, 'g', 3)
                       .arg(area, 0, 'g', 4)
                       .arg(src.target_fraction * area, 0, 'g', 4));
}

void RocksPage::refresh() {
  view_->set_scene(form().scene());
  show_kind();
  if (!loading()) timer_->start();
}

void RocksPage::pack_now() {
  timer_->stop();
  const Scene& s = form().scene();
  const auto start = std::chrono::steady_clock::now();
  DiscCloud cloud;
  // The packing runs on this thread (about 20 us per block); large counts are left to the run.
  constexpr int kPreviewLimit = 20000;
  const RockSourceSpec& src = s.dem.sources[0];
  const double zone = polygon_area(src.polygon);
  const double expected = src.count > 0 ? src.count
                                        : src.target_fraction * zone / (std::numbers::pi * mean_r2(src));
  if (expected > kPreviewLimit) {
    pack_error_.clear();
    packed_ = 0;
    info_->setText(tr("No preview for more than %1 blocks; the run packs them.").arg(kPreviewLimit));
    info_->setStyleSheet(QString());
    view_->set_discs(cloud);
    emit completeChanged();
    return;
  }
  try {
    for (const DiscSpec& d : scene_discs(s)) {
      cloud.x.push_back(d.position.x());
      cloud.y.push_back(d.position.y());
      cloud.radius.push_back(d.radius);
    }
    pack_error_.clear();
    packed_ = static_cast<int>(cloud.x.size());
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    double area = 0.0;
    for (double r : cloud.radius) area += std::numbers::pi * r * r;
    QString text = tr("Packed %1 blocks in %2 ms; solid volume %3 m3, mass %4 t per metre of wall.")
                       .arg(packed_)
                       .arg(ms, 0, 'f', 0)
                       .arg(area, 0, 'g', 3)
                       .arg(area * s.dem.thickness * s.dem.materials[0].rho / 1000.0, 0, 'g', 3);
    if (src.count <= 0 && zone > 0.0)
      text += tr(" Packed fraction %1 of the zone (target %2).")
                  .arg(area / zone, 0, 'g', 3)
                  .arg(src.target_fraction, 0, 'g', 3);
    info_->setText(text);
    info_->setStyleSheet(QString());
  } catch (const std::exception& e) {
    pack_error_ = e.what();
    packed_ = 0;
    info_->setText(QString::fromStdString(pack_error_));
    info_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
  }
  view_->set_discs(cloud);
  emit completeChanged();
}

// ------------------------------------------------------------------------------------- wall

WallPage::WallPage(DesignWizard* w)
    : FormPage(w, kWallPage, tr("Wall"),
               tr("A trapezoidal concrete wall, impact face towards the slope, base fixed; meshed "
                  "with Gmsh in triangles (T3 linear, T6 quadratic).")) {
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout;
  QFormLayout* f = nullptr;
  auto* shape = group(tr("Shape"), this, &f);
  auto [ox, oy] = pair("bodies[0].geometry.origin",
                       [](const Scene& s) { return s.bodies[0].geometry.origin; });
  auto* origin = new QWidget(this);
  auto* ol = new QHBoxLayout(origin);
  ol->setContentsMargins(0, 0, 0, 0);
  ol->addWidget(ox);
  ol->addWidget(oy);
  f->addRow(tr("Foot of the impact face x, y [m]"), origin);
  f->addRow(tr("Height [m]"), line("bodies[0].geometry.height",
                                   [](const Scene& s) { return num(s.bodies[0].geometry.height); }, "m"));
  f->addRow(tr("Base width [m]"), line("bodies[0].geometry.base_width",
                                       [](const Scene& s) { return num(s.bodies[0].geometry.base_width); }, "m"));
  f->addRow(tr("Top width [m]"), line("bodies[0].geometry.top_width",
                                      [](const Scene& s) { return num(s.bodies[0].geometry.top_width); }, "m"));
  f->addRow(tr("Vertical face"),
            choice("bodies[0].geometry.vertical",
                   {{tr("back (impact face battered)"), quoted("back")},
                    {tr("impact face"), quoted("impact")},
                    {tr("none (both battered)"), quoted("none")}},
                   [](const Scene& s) {
                     const VerticalFace v = s.bodies[0].geometry.vertical;
                     return quoted(v == VerticalFace::back ? "back" : v == VerticalFace::impact ? "impact" : "none");
                   }));
  left->addWidget(shape);
  auto* concrete = group(tr("Concrete"), this, &f);
  std::vector<std::pair<QString, std::string>> classes;
  for (const char* c : kConcreteClasses) classes.emplace_back(QString::fromLatin1(c), quoted(c));
  f->addRow(tr("Class (EN 1992-1-1)"),
            choice("design.concrete", classes, [](const Scene& s) { return quoted(s.design.concrete); }));
  f->addRow(tr("Young's modulus E"),
            line("materials[0].E", [](const Scene& s) { return num(s.materials[0].youngs_modulus / 1e9) + " GPa"; }, "Pa"));
  f->addRow(tr("Poisson's ratio"),
            line("materials[0].nu", [](const Scene& s) { return num(s.materials[0].poisson_ratio); }));
  f->addRow(tr("Density [kg/m3]"),
            line("materials[0].rho", [](const Scene& s) { return num(s.materials[0].density); }, "kg/m3"));
  f->addRow(tr("Partial factor gamma_c"),
            line("design.gamma_c", [](const Scene& s) { return num(s.design.gamma_c); }));
  f->addRow(tr("Base friction"),
            line("design.base_friction", [](const Scene& s) { return num(s.design.base_friction); }));
  f->addRow(tr("Freeboard [m]"),
            line("design.freeboard", [](const Scene& s) { return num(s.design.freeboard); }, "m"));
  f->addRow(tr("Allowed slide under impacts [m]"),
            line("design.allowed_slide", [](const Scene& s) { return num(s.design.allowed_slide); }, "m"));
  f->addRow(tr("Allowed rocking rotation [rad]"),
            line("design.allowed_rotation", [](const Scene& s) { return num(s.design.allowed_rotation); }, "rad"));
  f->addRow(tr("Bearing capacity [Pa] (0: not checked)"),
            line("design.bearing_capacity", [](const Scene& s) { return num(s.design.bearing_capacity); }, "Pa"));
  left->addWidget(concrete);
  auto* mesh = group(tr("Mesh"), this, &f);
  f->addRow(tr("Element count (met within 10 %)"),
            line("bodies[0].geometry.element_count",
                 [](const Scene& s) { return std::to_string(s.bodies[0].geometry.element_count); }));
  f->addRow(tr("Element order"),
            choice("bodies[0].order", {{tr("T3 (linear, as in the paper)"), "1"}, {tr("T6 (quadratic)"), "2"}},
                   [](const Scene& s) { return std::to_string(s.bodies[0].order); }));
  left->addWidget(mesh);
  add_error_label(left);
  layout->addLayout(left, 2);

  auto* right = new QVBoxLayout;
  view_ = new SceneView(this);
  view_->setObjectName(QStringLiteral("wall.view"));
  right->addWidget(view_, 1);
  info_ = new QLabel(this);
  info_->setObjectName(QStringLiteral("wall.info"));
  info_->setWordWrap(true);
  right->addWidget(info_);
  layout->addLayout(right, 3);

  timer_ = new QTimer(this);
  timer_->setSingleShot(true);
  timer_->setInterval(300);
  connect(timer_, &QTimer::timeout, this, &WallPage::mesh_now);
  mesh_now();
}

void WallPage::refresh() {
  if (!loading()) timer_->start();
}

void WallPage::mesh_now() {
  timer_->stop();
  // The wall alone: the preview shows its mesh, not the site.
  Scene s = form().scene();
  // Gmsh runs on this thread; very fine meshes are left to the run.
  constexpr int kPreviewLimit = 50000;
  if (s.bodies[0].geometry.element_count > kPreviewLimit) {
    mesh_error_.clear();
    elements_ = 0;
    view_->set_mesh(FeMesh{});
    info_->setText(tr("No mesh preview for more than %1 elements; the run meshes the wall.").arg(kPreviewLimit));
    info_->setStyleSheet(QString());
    emit completeChanged();
    return;
  }
  try {
    const FeMesh mesh = mesh_scene_body(s);
    mesh_error_.clear();
    elements_ = mesh.n_elements();
    s.dem.boundaries.clear();
    s.dem.sources.clear();
    view_->set_scene(s);
    view_->set_mesh(mesh);
    const int target = s.bodies[0].geometry.element_count;
    info_->setText(tr("Gmsh: %1 nodes, %2 %3 elements (asked for %4).")
                       .arg(mesh.n_nodes())
                       .arg(mesh.n_elements())
                       .arg(mesh.order == 1 ? "T3" : "T6")
                       .arg(target));
    info_->setStyleSheet(QString());
  } catch (const std::exception& e) {
    mesh_error_ = e.what();
    elements_ = 0;
    view_->set_mesh(FeMesh{});
    info_->setText(QString::fromStdString(mesh_error_));
    info_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
  }
  emit completeChanged();
}

// --------------------------------------------------------------------------------- accuracy

AccuracyPage::AccuracyPage(DesignWizard* w)
    : FormPage(w, kAccuracyPage, tr("Accuracy"),
               tr("The FE step DT sets both the cost and the coupling error: the staggered FE-DEM "
                  "step must resolve a rock's contact on the lightest wall node.")),
      calibration_(std::make_unique<CalibrationController>()) {
  auto* layout = new QVBoxLayout(this);
  auto* presets = new QGroupBox(tr("Preset"), this);
  auto* pl = new QHBoxLayout(presets);
  auto* buttons = new QButtonGroup(this);
  for (std::size_t k = 0; k < accuracy_presets().size(); ++k) {
    const AccuracyPreset& p = accuracy_presets()[k];
    const QString name = QString::fromUtf8(p.name.data(), static_cast<int>(p.name.size()));
    auto* r = new QRadioButton(
        tr("%1 (DT = %2 x the staggered contact limit, DEM safety %3)").arg(name).arg(p.dt_factor).arg(p.dem_safety),
        presets);
    r->setObjectName(QStringLiteral("preset.") + name);
    buttons->addButton(r);
    pl->addWidget(r);
    radios_.push_back(r);
    connect(r, &QRadioButton::clicked, this, [this, k]() { select_preset(static_cast<int>(k)); });
  }
  custom_ = new QRadioButton(tr("custom"), presets);
  custom_->setObjectName(QStringLiteral("preset.custom"));
  connect(custom_, &QRadioButton::clicked, this, [this]() { select_custom(); });
  buttons->addButton(custom_);
  pl->addWidget(custom_);
  layout->addWidget(presets);

  QFormLayout* f = nullptr;
  auto* run = group(tr("Run"), this, &f);
  f->addRow(tr("Simulated time [s]"),
            line("analysis.transient.duration", [](const Scene& s) { return num(s.transient.duration); }, "s"));
  f->addRow(tr("FE step DT [s]"),
            line("analysis.transient.dt", [](const Scene& s) { return num(s.transient.dt); }, "s"));
  f->addRow(tr("DEM safety (dt = safety x critical step)"),
            line("dem.safety", [](const Scene& s) { return num(s.dem.safety); }));
  auto* snaps = line("output.snapshots", [](const Scene& s) {
    std::string v = "[";
    for (std::size_t i = 0; i < s.output.snapshots.size(); ++i)
      v.append(i ? ", " : "").append(num(s.output.snapshots[i]));
    return v + "]";
  }, "s");
  // The list is typed as TOML ("[0, 0.5, 1]"); the generic binding quotes what is not a number,
  // so this field sends its text as it is.
  disconnect(snaps, &QLineEdit::textEdited, this, nullptr);
  connect(snaps, &QLineEdit::textEdited, this, [this, snaps]() {
    if (!loading()) form().set_field("output.snapshots", snaps->text().trimmed().toStdString());
  });
  f->addRow(tr("Snapshots [s] (the live view and the results slider show these)"), snaps);
  layout->addWidget(run);

  table_ = new QTableWidget(static_cast<int>(accuracy_presets().size()), 6, this);
  table_->setObjectName(QStringLiteral("accuracy.table"));
  table_->setHorizontalHeaderLabels({tr("preset"), tr("estimated run time"), tr("DEM steps per FE step"),
                                     tr("energy ledger error*"), tr("peak von Mises*"),
                                     tr("measured cost per step")});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->hide();
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setMaximumHeight(130);
  layout->addWidget(table_);
  auto* note = new QLabel(
      tr("* Measured with impactwall study on the paper's wall (samples/impact_wall.toml) over its "
         "first 1.2 s at each preset (docs/accuracy.md); your scene's figures will differ (the "
         "run reports its own ledger error in summary.json). The energy ledger error is the "
         "coupled balance error the run checks. The peak von Mises differs between presets by "
         "up to a quarter: the rock paths are chaotic, so a different step sends different "
         "rocks into the wall at different instants; a finer step does not make one peak more "
         "certain. The run time is estimated from a calibration: a short run of 1000 steps of "
         "this scene at each preset, timed step by step (the rocks still in the source zone, "
         "so a run with many impacts takes longer)."),
      this);
  note->setWordWrap(true);
  layout->addWidget(note);
  auto* cal = new QHBoxLayout;
  calib_button_ = new QPushButton(tr("Measure again"), this);
  calib_button_->setObjectName(QStringLiteral("accuracy.calibrate"));
  connect(calib_button_, &QPushButton::clicked, this, &AccuracyPage::calibrate);
  cal->addWidget(calib_button_);
  calib_info_ = new QLabel(this);
  calib_info_->setObjectName(QStringLiteral("accuracy.info"));
  calib_info_->setWordWrap(true);
  cal->addWidget(calib_info_, 1);
  layout->addLayout(cal);
  layout->addStretch();
  add_error_label(layout);

  connect(calibration_.get(), &CalibrationController::measured, this,
          [this](int index, Calibration c) {
            if (index >= 0 && static_cast<std::size_t>(index) < measured_.size())
              measured_[static_cast<std::size_t>(index)] = c;
            fill_table();
          });
  connect(calibration_.get(), &CalibrationController::finished, this, [this]() {
    calib_button_->setEnabled(true);
    calib_info_->setText(tr("Calibrated on this scene."));
  });
  measured_.resize(accuracy_presets().size());
  refresh();
}

void AccuracyPage::initializePage() {
  if (!calibration_->running()) calibrate();
}

void AccuracyPage::cleanupPage() {
  calibration_->cancel();
  calibration_->wait();
  calib_button_->setEnabled(true);
}

bool AccuracyPage::calibrating() const { return calibration_->running(); }

void AccuracyPage::calibrate() {
  if (!form().valid()) return;
  std::vector<Scene> scenes;
  for (const AccuracyPreset& p : accuracy_presets()) {
    Scene s = form().scene();
    s.accuracy = std::string(p.name);   // the calibration resolves DT from the mesh
    s.transient.dt = 0.0;
    s.dem.dt_auto = true;
    s.dem.safety = p.dem_safety;
    scenes.push_back(s);
  }
  measured_.assign(accuracy_presets().size(), Calibration{});
  calib_button_->setEnabled(false);
  calib_info_->setText(tr("Measuring the cost of a step (three short runs in the background)..."));
  calibration_->start(scenes);
  fill_table();
}

void AccuracyPage::select_preset(int index) {
  const AccuracyPreset& p = accuracy_presets()[static_cast<std::size_t>(index)];
  form().set_accuracy(std::string(p.name), 0.0, 0.0);
  show_step();
}

void AccuracyPage::select_custom() {
  const Scene& s = form().scene();
  if (s.accuracy.empty()) return;
  // Start from what the preset resolved to (the calibration's DT), else the sample's 4e-6 s.
  double dt = 4e-6;
  for (std::size_t k = 0; k < accuracy_presets().size() && k < measured_.size(); ++k)
    if (accuracy_presets()[k].name == s.accuracy && measured_[k].fe_dt > 0.0) dt = measured_[k].fe_dt;
  form().set_accuracy("", dt, s.dem.safety);
  show_step();
}

void AccuracyPage::refresh() {
  const Scene& s = form().scene();
  for (std::size_t k = 0; k < radios_.size(); ++k)
    radios_[k]->setChecked(s.accuracy == accuracy_presets()[k].name);
  custom_->setChecked(s.accuracy.empty());
  // The step keys are the preset's while one is chosen.
  for (const char* key : {"analysis.transient.dt", "dem.safety"})
    if (auto* e = findChild<QLineEdit*>(QString::fromLatin1(key))) e->setEnabled(s.accuracy.empty());
  fill_table();
}

void AccuracyPage::show_step() {
  // Called when the mode changes only: a refresh while the user types must not overwrite the
  // field (an intermediate text may be invalid).
  const Scene& s = form().scene();
  for (const char* key : {"analysis.transient.dt", "dem.safety"})
    if (auto* e = findChild<QLineEdit*>(QString::fromLatin1(key)))
      e->setText(QString::fromStdString(
          key[0] == 'a' ? (s.transient.dt > 0.0 ? num(s.transient.dt) : std::string("(from the preset)"))
                        : num(s.dem.safety)));
}

void AccuracyPage::fill_table() {
  const double duration = form().scene().transient.duration;
  auto set = [this](int r, int c, const QString& text) {
    auto* it = new QTableWidgetItem(text);
    table_->setItem(r, c, it);
  };
  for (std::size_t k = 0; k < accuracy_presets().size(); ++k) {
    const AccuracyPreset& p = accuracy_presets()[k];
    const int r = static_cast<int>(k);
    set(r, 0, QString::fromUtf8(p.name.data(), static_cast<int>(p.name.size())));
    const Calibration& c = k < measured_.size() ? measured_[k] : Calibration{};
    if (!c.error.empty()) {
      set(r, 1, tr("fails: ") + QString::fromStdString(c.error));
      set(r, 2, QString());
      set(r, 5, QString());
    } else if (c.seconds_per_step > 0.0) {
      const double steps = duration / c.fe_dt;
      const double est = steps * c.seconds_per_step;
      set(r, 1, est < 120 ? tr("%1 s").arg(est, 0, 'f', 0) : tr("%1 min").arg(est / 60.0, 0, 'f', 1));
      set(r, 2, QString::number(c.substeps));
      set(r, 5, tr("%1 us (%2 steps)").arg(c.seconds_per_step * 1e6, 0, 'f', 1).arg(c.steps_measured));
    } else {
      set(r, 1, calibration_->running() ? tr("measuring...") : tr("not measured"));
      set(r, 2, QString());
      set(r, 5, QString());
    }
    set(r, 3, tr("%1 %").arg(100.0 * p.impact_wall.ledger_error, 0, 'f', 2));
    set(r, 4, tr("%1 MPa").arg(p.impact_wall_peak_von_mises / 1e6, 0, 'f', 1));
  }
}

}  // namespace iw::gui

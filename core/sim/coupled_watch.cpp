// The rocks and the wall's stresses watched by a coupled run (coupled_watch.h).
#include "core/sim/coupled_watch.h"

#include "core/io/results_writer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>

namespace iw {

RockWatch::RockWatch(const DemSystem& sim, double x_lo, double x_hi) : x_lo_(x_lo), x_hi_(x_hi) {
  double x_mean = 0.0;
  for (double x : sim.discs().x) x_mean += x;
  x_mean /= std::max<std::size_t>(1, sim.discs().size());
  uphill_left_ = x_mean < 0.5 * (x_lo + x_hi);
  for (int id : sim.ids()) id_end_ = std::max(id_end_, id + 1);
  passed_.assign(static_cast<std::size_t>(id_end_), 0);
  speed_.assign(static_cast<std::size_t>(id_end_), -1.0);
  speed2_.assign(static_cast<std::size_t>(id_end_), -1.0);
}

void RockWatch::observe(const DemSystem& sim, CoupledRunResult& r) {
  const Discs& d = sim.discs();
  const std::vector<int>& ids = sim.ids();
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double x = d.x[i], rad = d.radius[i];
    const std::size_t id = static_cast<std::size_t>(ids[i]);
    if (x >= x_lo_ - rad && x <= x_hi_ + rad) {
      r.highest_at_wall = std::max(r.highest_at_wall, d.y[i] + rad);
      const double v2 = d.vx[i] * d.vx[i] + d.vy[i] * d.vy[i];
      if (v2 > speed2_[id]) {
        speed2_[id] = v2;
        speed_[id] = std::max(speed_[id], std::hypot(d.vx[i], d.vy[i]));
      }
      r.max_energy_at_wall = std::max(
          r.max_energy_at_wall, 0.5 * (d.mass[i] * v2 + d.inertia[i] * d.omega[i] * d.omega[i]));
    }
    if (uphill_left_ ? x > x_hi_ : x < x_lo_) passed_[id] = 1;
  }
}

std::uint64_t RockWatch::passed_count() const {
  return static_cast<std::uint64_t>(std::count(passed_.begin(), passed_.end(), 1));
}

void RockWatch::finish(const DemSystem& sim, double thickness, double block_width,
                       CoupledRunResult& r) const {
  r.passed = static_cast<int>(passed_count());
  // A block (dem.rocks = "blocks") is a sphere spread over the effective width b: its volume
  // in the model is (4/3) pi r^3 t / b, the disc's area times 4 r / (3 b).
  auto block_share = [&](double radius) {
    return block_width > 0.0 ? 4.0 * radius / (3.0 * block_width) : 1.0;
  };
  for (std::size_t i = 0; i < sim.discs().size(); ++i)
    if (passed_[static_cast<std::size_t>(sim.ids()[i])] == 0) {
      ++r.retained;
      r.retained_volume += std::numbers::pi * sim.discs().radius[i] * sim.discs().radius[i] *
                           thickness * block_share(sim.discs().radius[i]);
    }
  std::vector<double> v;
  for (double speed : speed_)
    if (speed >= 0.0) v.push_back(speed);
  r.rocks_at_wall = static_cast<int>(v.size());
  if (!v.empty()) {
    std::sort(v.begin(), v.end());
    // Nearest-rank 95th percentile.
    const std::size_t rank =
        static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size())));
    r.speed_95_at_wall = v[std::max<std::size_t>(rank, 1) - 1];
    r.max_speed_at_wall = v.back();
  }
}

void RockWatch::save(CheckpointWriter& out) const {
  out.put(uphill_left_);
  out.put<std::uint64_t>(passed_count());
  for (int id = 0; id < id_end_; ++id)
    if (passed_[static_cast<std::size_t>(id)] != 0) out.put(id);
  out.put<std::uint64_t>(static_cast<std::uint64_t>(
      std::count_if(speed_.begin(), speed_.end(), [](double v) { return v >= 0.0; })));
  for (int id = 0; id < id_end_; ++id)
    if (speed_[static_cast<std::size_t>(id)] >= 0.0) {
      out.put(id);
      out.put(speed_[static_cast<std::size_t>(id)]);
    }
}

void RockWatch::restore(CheckpointReader& in) {
  bool uphill = uphill_left_;
  in.get(uphill);
  if (uphill != uphill_left_) in.damaged("its wall side differs from the scene's");
  auto rock = [&](int id) {
    if (id < 0 || id >= id_end_) in.damaged("it names a rock the scene does not have");
    return static_cast<std::size_t>(id);
  };
  for (std::uint64_t k = in.count(4); k > 0; --k) passed_[rock(in.get<int>())] = 1;
  for (std::uint64_t k = in.count(12); k > 0; --k) {
    const std::size_t id = rock(in.get<int>());
    speed_[id] = in.get<double>();
    speed2_[id] = speed_[id] * speed_[id];
  }
}

NodeStressHistory::NodeStressHistory(const FeModel& model, bool enabled)
    : enabled_(enabled),
      n_nodes_(model.mesh().n_nodes()),
      peak_(static_cast<std::size_t>(n_nodes_), 0.0),
      peak_t_(static_cast<std::size_t>(n_nodes_), 0.0) {
  if (enabled_) recovery_ = std::make_unique<StressRecovery>(model);
}

void NodeStressHistory::record(double t, const Eigen::VectorXd& u, CoupledRunResult& r) {
  if (!enabled_) return;
  if (!current_) {
    recovery_->recover(u, stress_);
    current_ = true;
  }
  const StressField& s = stress_;
  hist_t_.push_back(t);
  for (int i = 0; i < n_nodes_; ++i) {
    const double vm = s.von_mises_nodal(i);
    // Principal stresses of the nodal (averaged) state.
    const double c = 0.5 * (s.nodal(i, 0) + s.nodal(i, 1));
    const double rad = std::hypot(0.5 * (s.nodal(i, 0) - s.nodal(i, 1)), s.nodal(i, 2));
    if (c + rad > r.max_tension) {
      r.max_tension = c + rad;
      r.max_tension_node = i;
      r.max_tension_time = t;
    }
    if (rad - c > r.max_compression) {
      r.max_compression = rad - c;
      r.max_compression_node = i;
      r.max_compression_time = t;
    }
    hist_.push_back(static_cast<float>(s.nodal(i, 0)));
    hist_.push_back(static_cast<float>(s.nodal(i, 1)));
    hist_.push_back(static_cast<float>(s.nodal(i, 2)));
    hist_.push_back(static_cast<float>(vm));
    if (vm > peak_[static_cast<std::size_t>(i)] || hist_t_.size() == 1) {
      peak_[static_cast<std::size_t>(i)] = vm;
      peak_t_[static_cast<std::size_t>(i)] = t;
    }
  }
}

void NodeStressHistory::finish(const FeMesh& mesh, int count, ResultsWriter* writer,
                               CoupledRunResult& r) const {
  if (!enabled_ || hist_t_.empty()) return;
  std::vector<int> order(static_cast<std::size_t>(n_nodes_));
  std::iota(order.begin(), order.end(), 0);
  const std::size_t k_nodes = std::min<std::size_t>(static_cast<std::size_t>(count), order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k_nodes),
                    order.end(), [&](int a, int b) {
                      return peak_[static_cast<std::size_t>(a)] > peak_[static_cast<std::size_t>(b)];
                    });
  const std::size_t n = static_cast<std::size_t>(n_nodes_);
  for (std::size_t q = 0; q < k_nodes; ++q) {
    const int node = order[q];
    NodeHistory h;
    h.node = node;
    h.position = mesh.nodes.row(node).transpose();
    h.max_von_mises = peak_[static_cast<std::size_t>(node)];
    h.time_of_max = peak_t_[static_cast<std::size_t>(node)];
    h.t = hist_t_;
    for (std::size_t rec = 0; rec < hist_t_.size(); ++rec) {
      const std::size_t at = (rec * n + static_cast<std::size_t>(node)) * 4;
      h.sigma_xx.push_back(hist_[at]);
      h.sigma_yy.push_back(hist_[at + 1]);
      h.sigma_xy.push_back(hist_[at + 2]);
      h.von_mises.push_back(hist_[at + 3]);
    }
    if (writer) {
      const std::string name = "critical_" + std::to_string(q + 1);
      writer->add_probe(name, h.position.x(), h.position.y(), node);
      for (std::size_t rec = 0; rec < h.t.size(); ++rec)
        writer->append_probe(name, h.t[rec], h.sigma_xx[rec], h.sigma_yy[rec], h.sigma_xy[rec],
                             h.von_mises[rec]);
    }
    r.critical.push_back(std::move(h));
  }
}

void NodeStressHistory::save(CheckpointWriter& out) const {
  out.put(hist_);
  out.put(hist_t_);
  out.put(peak_);
  out.put(peak_t_);
}

void NodeStressHistory::restore(CheckpointReader& in) {
  in.get(hist_);
  in.get(hist_t_);
  in.get(peak_);
  in.get(peak_t_);
  if (peak_.size() != static_cast<std::size_t>(n_nodes_) || peak_t_.size() != peak_.size() ||
      hist_.size() != hist_t_.size() * 4 * static_cast<std::size_t>(enabled_ ? n_nodes_ : 0))
    in.damaged("its stress histories do not fit the scene's mesh");
}

}  // namespace iw

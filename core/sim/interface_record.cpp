// InterfaceRecord (see interface_record.h).
#include "core/sim/interface_record.h"

#include "core/coupling/pinballs.h"
#include "core/error.h"
#include "core/fem/mesh.h"
#include "core/io/results_writer.h"
#include "core/sim/checkpoint.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace iw {

InterfaceRecord::InterfaceRecord(std::vector<int> nodes, int n_dofs, int every, double dt)
    : nodes_(std::move(nodes)), every_(every), dt_(dt) {
  if (every < 1) throw std::invalid_argument("InterfaceRecord: every must be >= 1");
  if (!(std::isfinite(dt) && dt > 0.0))
    throw std::invalid_argument("InterfaceRecord: dt must be finite and > 0");
  std::vector<char> recorded(static_cast<std::size_t>(std::max(n_dofs, 0)), 0);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i] < 0 || 2 * nodes_[i] + 1 >= n_dofs || (i > 0 && nodes_[i] <= nodes_[i - 1]))
      throw std::invalid_argument("InterfaceRecord: nodes must be ascending nodes of the model");
    recorded[static_cast<std::size_t>(2 * nodes_[i])] = 1;
    recorded[static_cast<std::size_t>(2 * nodes_[i] + 1)] = 1;
  }
  for (int d = 0; d < n_dofs; ++d)
    if (recorded[static_cast<std::size_t>(d)] == 0) other_dofs_.push_back(d);
  sum_.assign(2 * nodes_.size(), 0.0);
  row_.assign(2 * nodes_.size(), 0.0);
}

std::vector<int> InterfaceRecord::reachable_nodes(const FeMesh& mesh, const PinballLayout& layout) {
  std::vector<char> reached(static_cast<std::size_t>(mesh.n_nodes()), 0);
  for (std::size_t k = 0; k < layout.size(); ++k)
    for (int node : layout.nodes(k)) reached[static_cast<std::size_t>(node)] = 1;
  std::vector<int> nodes;
  for (int i = 0; i < mesh.n_nodes(); ++i)
    if (reached[static_cast<std::size_t>(i)] != 0) nodes.push_back(i);
  return nodes;
}

void InterfaceRecord::start(ResultsWriter& writer) const {
  writer.start_interface_loads(nodes_, every_, dt_);
}

void InterfaceRecord::add(long step, const Eigen::VectorXd& load, ResultsWriter* writer,
                          bool last) {
  for (int d : other_dofs_)
    if (load(d) != 0.0)
      throw std::logic_error("interface record: the coupling load reaches DOF " +
                             std::to_string(d) + ", outside the recorded nodes");
  if (count_ == 0) first_step_ = step;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    sum_[2 * i] += load(2 * nodes_[i]);
    sum_[2 * i + 1] += load(2 * nodes_[i] + 1);
  }
  ++count_;
  if (count_ == every_ || last) write_row(writer);
}

void InterfaceRecord::close(ResultsWriter* writer) {
  if (count_ > 0) write_row(writer);
}

void InterfaceRecord::write_row(ResultsWriter* writer) {
  const double n = static_cast<double>(count_);
  for (std::size_t k = 0; k < sum_.size(); ++k) row_[k] = sum_[k] / n;
  // The times as the FE's own: step x dt (FeAnalysis::transient_time).
  const double t0 = static_cast<double>(first_step_ - 1) * dt_;
  const double t1 = static_cast<double>(first_step_ - 1 + count_) * dt_;
  if (writer) writer->append_interface_loads(t0, t1, row_);
  std::fill(sum_.begin(), sum_.end(), 0.0);
  count_ = 0;
}

void InterfaceRecord::save(CheckpointWriter& out) const {
  out.tag("interface_loads");
  out.put(sum_);
  out.put<std::int64_t>(first_step_);
  out.put<std::int64_t>(count_);
}

void InterfaceRecord::restore(CheckpointReader& in) {
  in.tag("interface_loads");
  std::vector<double> sum;
  in.get(sum);
  if (sum.size() != sum_.size()) in.damaged("its interface record does not fit the scene's mesh");
  sum_ = std::move(sum);
  first_step_ = static_cast<long>(in.get<std::int64_t>());
  count_ = static_cast<long>(in.get<std::int64_t>());
  if (count_ < 0 || count_ >= every_) in.damaged("its interface record interval is out of range");
}

WallLoadRecord::WallLoadRecord(const FeMesh& mesh, std::vector<int> nodes, int every, double dt)
    : nodes_(std::move(nodes)), every_(every), dt_(dt) {
  if (every < 1) throw std::invalid_argument("WallLoadRecord: every must be >= 1");
  if (!(std::isfinite(dt) && dt > 0.0))
    throw std::invalid_argument("WallLoadRecord: dt must be finite and > 0");
  for (int v : nodes_) {
    if (v < 0 || v >= mesh.n_nodes())
      throw std::invalid_argument("WallLoadRecord: a node outside the mesh");
    x_.push_back(mesh.nodes(v, 0));
    y_.push_back(mesh.nodes(v, 1));
  }
}

void WallLoadRecord::start(ResultsWriter& writer) { writer.start_wall_load(); }

void WallLoadRecord::add(long step, const Eigen::VectorXd& load, WallLoadHistory& history,
                         ResultsWriter* writer, bool last) {
  if (count_ == 0) first_step_ = step;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const double fx = load(2 * nodes_[i]), fy = load(2 * nodes_[i] + 1);
    sum_[0] += fx;
    sum_[1] += fy;
    sum_[2] += y_[i] * fx;
    sum_[3] += x_[i] * fy;
  }
  ++count_;
  if (count_ == every_ || last) write_row(history, writer);
}

void WallLoadRecord::close(WallLoadHistory& history, ResultsWriter* writer) {
  if (count_ > 0) write_row(history, writer);
}

void WallLoadRecord::write_row(WallLoadHistory& history, ResultsWriter* writer) {
  const double n = static_cast<double>(count_);
  const double t0 = static_cast<double>(first_step_ - 1) * dt_;
  const double t1 = static_cast<double>(first_step_ - 1 + count_) * dt_;
  history.t_start.push_back(t0);
  history.t_end.push_back(t1);
  history.fx.push_back(sum_[0] / n);
  history.fy.push_back(sum_[1] / n);
  history.y_fx.push_back(sum_[2] / n);
  history.x_fy.push_back(sum_[3] / n);
  if (writer)
    writer->append_wall_load(t0, t1, history.fx.back(), history.fy.back(), history.y_fx.back(),
                             history.x_fy.back());
  for (double& v : sum_) v = 0.0;
  count_ = 0;
}

void WallLoadRecord::save(CheckpointWriter& out, const WallLoadHistory& history) const {
  out.tag("wall_load");
  for (double v : sum_) out.put(v);
  out.put<std::int64_t>(first_step_);
  out.put<std::int64_t>(count_);
  out.put(history.t_start);
  out.put(history.t_end);
  out.put(history.fx);
  out.put(history.fy);
  out.put(history.y_fx);
  out.put(history.x_fy);
}

void WallLoadRecord::restore(CheckpointReader& in, WallLoadHistory& history) {
  in.tag("wall_load");
  for (double& v : sum_) in.get(v);
  first_step_ = static_cast<long>(in.get<std::int64_t>());
  count_ = static_cast<long>(in.get<std::int64_t>());
  if (count_ < 0 || count_ >= every_) in.damaged("its wall load interval is out of range");
  in.get(history.t_start);
  in.get(history.t_end);
  in.get(history.fx);
  in.get(history.fy);
  in.get(history.y_fx);
  in.get(history.x_fy);
  const std::size_t n = history.t_end.size();
  if (history.t_start.size() != n || history.fx.size() != n || history.fy.size() != n ||
      history.y_fx.size() != n || history.x_fy.size() != n)
    in.damaged("its wall load history has columns of different lengths");
}

}  // namespace iw

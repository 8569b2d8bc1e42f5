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

void InterfaceRecord::save(StateOut& out) const {
  out.tag("interface_loads");
  out.put(sum_);
  out.put<std::int64_t>(first_step_);
  out.put<std::int64_t>(count_);
}

void InterfaceRecord::restore(StateIn& in) {
  in.tag("interface_loads");
  std::vector<double> sum;
  in.get(sum);
  if (sum.size() != sum_.size()) in.damaged("its interface record does not fit the scene's mesh");
  sum_ = std::move(sum);
  first_step_ = static_cast<long>(in.get<std::int64_t>());
  count_ = static_cast<long>(in.get<std::int64_t>());
  if (count_ < 0 || count_ >= every_) in.damaged("its interface record interval is out of range");
}

}  // namespace iw

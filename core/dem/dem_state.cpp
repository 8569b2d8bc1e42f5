// DemSystem checkpoints (see dem_system.h): what carries over from one step to the next is
// written in a fixed order and read back in the same order, doubles as their bytes. Members
// derived from the scene by the constructor (laws, skin, parameters, rigid lines) are not saved;
// scratch arrays refilled by every force evaluation are not either.
#include "core/dem/dem_system.h"

#include "core/state_stream.h"

namespace iw {
namespace {

void put_pairs(CheckpointWriter& out, const std::vector<DiscPair>& v) {
  out.put<std::uint64_t>(v.size());
  for (const auto& p : v) {
    out.put<std::uint64_t>(p.i);
    out.put<std::uint64_t>(p.j);
  }
}
void get_pairs(CheckpointReader& in, std::vector<DiscPair>& v) {
  v.resize(in.count(16));
  for (auto& p : v) {
    p.i = in.get<std::uint64_t>();
    p.j = in.get<std::uint64_t>();
  }
}
void put_couples(CheckpointWriter& out, const std::vector<std::pair<std::size_t, std::size_t>>& v) {
  out.put<std::uint64_t>(v.size());
  for (const auto& p : v) {
    out.put<std::uint64_t>(p.first);
    out.put<std::uint64_t>(p.second);
  }
}
void get_couples(CheckpointReader& in, std::vector<std::pair<std::size_t, std::size_t>>& v) {
  v.resize(in.count(16));
  for (auto& p : v) {
    p.first = in.get<std::uint64_t>();
    p.second = in.get<std::uint64_t>();
  }
}
void put_points(CheckpointWriter& out, const std::vector<Eigen::Vector2d>& v) {
  out.put<std::uint64_t>(v.size());
  for (const auto& p : v) out.put(p);
}
void get_points(CheckpointReader& in, std::vector<Eigen::Vector2d>& v) {
  v.resize(in.count(16));
  for (auto& p : v) in.get(p);
}
void put_point_lists(CheckpointWriter& out, const std::vector<std::vector<Eigen::Vector2d>>& v) {
  out.put<std::uint64_t>(v.size());
  for (const auto& l : v) put_points(out, l);
}
void get_point_lists(CheckpointReader& in, std::vector<std::vector<Eigen::Vector2d>>& v) {
  v.resize(in.count(8));
  for (auto& l : v) get_points(in, l);
}
void put_energy(CheckpointWriter& out, const DemEnergy& e) {
  for (double x : {e.kinetic, e.potential, e.spring_normal, e.spring_tangential, e.damping_normal,
                   e.damping_tangential, e.friction, e.rolling, e.drag, e.removed, e.transferred})
    out.put(x);
}
void get_energy(CheckpointReader& in, DemEnergy& e) {
  for (double* x : {&e.kinetic, &e.potential, &e.spring_normal, &e.spring_tangential,
                    &e.damping_normal, &e.damping_tangential, &e.friction, &e.rolling, &e.drag,
                    &e.removed, &e.transferred})
    in.get(*x);
}

}  // namespace

void DemSystem::save_state(CheckpointWriter& out) const {
  out.tag("dem_system");
  const Discs& d = discs_;
  for (const auto* v : {&d.x, &d.y, &d.vx, &d.vy, &d.theta, &d.omega, &d.fx, &d.fy, &d.torque,
                        &d.radius, &d.mass, &d.inertia})
    out.put(*v);
  out.put(d.material);
  out.put(ids_);
  // Verlet lists and the positions of their last build.
  put_pairs(out, pairs_);
  put_couples(out, boundary_candidates_);
  out.put(x_ref_);
  out.put(y_ref_);
  out.put(neighbours_stale_);
  out.put<std::int64_t>(neighbour_rebuilds_);
  auto put_history = [&](const std::vector<History>& h) {
    out.put<std::uint64_t>(h.size());
    for (const auto& e : h) {
      out.put(e.key);
      out.put(e.spring);
    }
  };
  if (history_keyed_) {
    put_history(pair_history_);
  } else {
    std::vector<History> keyed;
    keyed_pair_history(keyed);
    put_history(keyed);
  }
  put_history(boundary_history_);
  // Pinballs: kinematics, candidates, histories and the forces of the last evaluation.
  const Pinballs& p = pinballs_;
  for (const auto* v : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.radius}) out.put(*v);
  out.put(p.body);
  put_pairs(out, pin_pairs_);
  put_history(pin_history_);
  put_pairs(out, pin_pin_pairs_);
  put_history(pin_pin_history_);
  out.put<std::uint64_t>(pinball_forces_.size());
  for (const auto& f : pinball_forces_) {
    out.put<std::uint64_t>(f.pinball);
    out.put(f.point);
    out.put(f.force);
    out.put(f.moment);
  }
  // Driven edges.
  out.put<std::uint64_t>(edges_.lines.size());
  for (const auto& l : edges_.lines) put_points(out, l.points);
  put_point_lists(out, edges_.velocity);
  put_couples(out, edge_candidates_);
  put_history(edge_history_);
  out.put<std::uint64_t>(edge_forces_.size());
  for (const auto& f : edge_forces_) {
    out.put<std::uint64_t>(f.line);
    out.put(f.segment);
    out.put(f.s);
    out.put(f.point);
    out.put(f.force);
  }
  put_point_lists(out, edge_ref_);
  out.put(px_ref_);
  out.put(py_ref_);
  out.put(released_spring_energy_);
  out.put(damping_normal_last_);
  // Clock, counters and the ledger.
  out.put(time_);
  out.put<std::int64_t>(steps_);
  out.put(removed_count_);
  put_energy(out, energy_);
  out.put(initial_energy_);
  out.put(energy_scale_);
  out.put(initial_potential_);
  // The sleep rule's state, only when the scene has it on (a checkpoint without it is unchanged).
  if (parameters_.sleep.enabled) {
    out.tag("dem_sleep");
    out.put(asleep_);
    out.put(still_);
    out.put(energy_.slept);
  }
  out.tag("dem_system_end");
}

void DemSystem::restore_state(CheckpointReader& in) {
  in.tag("dem_system");
  restore_discs(in);
  restore_neighbours(in);
  restore_pinballs(in);
  restore_edges(in);
  restore_ledger(in);
  in.tag("dem_system_end");
  check_restored_indices(in);
  // The per-disc index of the pair list is derived from it.
  index_pairs_by_disc();
  // The disc-disc springs go into the restored list now, so that whatever reads them before the
  // next step (set_sleep waking sleepers, n_contacts) finds them in place. A list marked stale
  // does not match the discs: its springs stay by key until the rebuild.
  if (!neighbours_stale_) place_pair_history();
}

void DemSystem::read_history(CheckpointReader& in, std::vector<History>& h) {
  h.resize(in.count(24));
  for (auto& e : h) {
    in.get(e.key);
    in.get(e.spring);
  }
}

void DemSystem::restore_discs(CheckpointReader& in) {
  Discs& d = discs_;
  for (auto* v : {&d.x, &d.y, &d.vx, &d.vy, &d.theta, &d.omega, &d.fx, &d.fy, &d.torque,
                  &d.radius, &d.mass, &d.inertia})
    in.get(*v);
  in.get(d.material);
  in.get(ids_);
  const std::size_t n = d.x.size();
  for (const auto* v : {&d.y, &d.vx, &d.vy, &d.theta, &d.omega, &d.fx, &d.fy, &d.torque,
                        &d.radius, &d.mass, &d.inertia})
    if (v->size() != n) in.damaged("disc arrays of different lengths");
  if (d.material.size() != n || ids_.size() != n) in.damaged("disc arrays of different lengths");
}

void DemSystem::restore_neighbours(CheckpointReader& in) {
  get_pairs(in, pairs_);
  get_couples(in, boundary_candidates_);
  in.get(x_ref_);
  in.get(y_ref_);
  in.get(neighbours_stale_);
  neighbour_rebuilds_ = static_cast<long>(in.get<std::int64_t>());
  read_history(in, pair_history_);   // placed into the list by restore_state
  history_keyed_ = true;
  read_history(in, boundary_history_);
}

void DemSystem::restore_pinballs(CheckpointReader& in) {
  Pinballs& p = pinballs_;
  const std::size_t n_pins = p.size();
  for (auto* v : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.radius}) in.get(*v);
  in.get(p.body);
  if (p.x.size() != n_pins || p.body.size() != n_pins)
    in.damaged("it has " + std::to_string(p.x.size()) + " pinballs, the scene " +
               std::to_string(n_pins));
  get_pairs(in, pin_pairs_);
  read_history(in, pin_history_);
  get_pairs(in, pin_pin_pairs_);
  read_history(in, pin_pin_history_);
  pinball_forces_.resize(in.count(48));
  for (auto& f : pinball_forces_) {
    f.pinball = in.get<std::uint64_t>();
    in.get(f.point);
    in.get(f.force);
    in.get(f.moment);
  }
}

void DemSystem::restore_edges(CheckpointReader& in) {
  if (in.count(8) != edges_.lines.size()) in.damaged("the FE edges differ from the scene's");
  for (auto& l : edges_.lines) get_points(in, l.points);
  get_point_lists(in, edges_.velocity);
  get_couples(in, edge_candidates_);
  read_history(in, edge_history_);
  edge_forces_.resize(in.count(52));
  for (auto& f : edge_forces_) {
    f.line = in.get<std::uint64_t>();
    in.get(f.segment);
    in.get(f.s);
    in.get(f.point);
    in.get(f.force);
  }
  get_point_lists(in, edge_ref_);
  in.get(px_ref_);
  in.get(py_ref_);
}

void DemSystem::restore_ledger(CheckpointReader& in) {
  in.get(released_spring_energy_);
  in.get(damping_normal_last_);
  in.get(time_);
  steps_ = static_cast<long>(in.get<std::int64_t>());
  in.get(removed_count_);
  get_energy(in, energy_);
  in.get(initial_energy_);
  in.get(energy_scale_);
  in.get(initial_potential_);
  if (parameters_.sleep.enabled) {
    const std::size_t n = discs_.x.size();
    in.tag("dem_sleep");
    in.get(asleep_);
    in.get(still_);
    in.get(energy_.slept);
    if (asleep_.size() != n || still_.size() != n) in.damaged("sleep arrays of the wrong length");
    for (std::uint8_t a : asleep_)
      if (a > 1) in.damaged("a sleep state out of range");
  }
}

void DemSystem::check_restored_indices(CheckpointReader& in) const {
  // Indices the engine follows without checks: in range, or the checkpoint is refused.
  const std::size_t n = discs_.x.size(), n_pins = pinballs_.size();
  const std::size_t n_lines = edges_.lines.size();
  for (const auto& q : pairs_)
    if (q.i >= q.j || q.j >= n) in.damaged("a listed disc pair is out of range");
  for (const auto& q : pin_pairs_)
    if (q.i >= n || q.j >= n_pins) in.damaged("a disc-pinball pair is out of range");
  for (const auto& q : pin_pin_pairs_)
    if (q.i >= q.j || q.j >= n_pins) in.damaged("a pinball pair is out of range");
  for (const auto& c : boundary_candidates_)
    if (c.first >= n || c.second >= lines_.size())
      in.damaged("a boundary candidate is out of range");
  for (const auto& c : edge_candidates_)
    if (c.first >= n || c.second >= n_lines) in.damaged("an edge candidate is out of range");
  for (int m : discs_.material)
    if (m < 0 || static_cast<std::size_t>(m) >= materials_.size())
      in.damaged("a disc refers to a material the scene does not have");
}

}  // namespace iw

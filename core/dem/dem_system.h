// The DEM engine: discs with rotation (Teixeira et al., section 3), NBS contact search, linear
// spring-dashpot normal and Cundall-Strack tangential contacts with per-pair history, rigid
// polylines, optional rolling resistance and air drag, gravity as its own effect, the critical
// time step, and an energy ledger. Integrator: velocity Verlet in kick-drift-kick form (second
// order; forces use the half-step velocity, which the critical-step formula assumes).
#pragma once

#include "core/contact/contact_force.h"
#include "core/contact/contact_laws.h"
#include "core/contact/boundary_contact.h"
#include "core/dem/cell_grid.h"
#include "core/dem/discs.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace iw {

class CheckpointWriter;
class CheckpointReader;

/// Contact properties of a rock material or a boundary, named as the scene's keys are
/// (docs/scene-format.md).
struct ContactProperties {
  double e_n = 0.5;                  ///< normal restitution in (0, 1]
  double e_t = 0.9;                  ///< tangential restitution of the spring-dashpot in (0, 1]
  double mu = 0.5;                   ///< sliding friction
  double rolling_resistance = 0.0;   ///< mu_r [-]
  /// R_t in [1/3, 1]: the tangential restitution of the rock's centre (docs/design.md,
  /// "Tangential restitution R_t"); 0: not given, the tangential dashpot follows e_t.
  double R_t = 0.0;
};

/// Pinballs (Teixeira et al., section 4): massless discs embedded in the boundary elements of an FE body.
/// The coupling sets their kinematics before every step (they move with the body, not by the
/// integrator); the contact forces on them come back through DemSystem::pinball_forces().
struct Pinballs {
  std::vector<double> x, y;     ///< centre [m]
  std::vector<double> vx, vy;   ///< centre velocity [m/s]
  std::vector<double> omega;    ///< the element's rigid rotation rate [rad/s]
  std::vector<double> radius;   ///< [m]
  std::vector<int> body;        ///< FE body; indexes the surface properties
  /// The polyline surface (coupling.pinball_surface = "polyline", the default; empty: each
  /// pinball is its sphere, as in Teixeira et al.). Pinball k's face point P_k = centre + r n_k lies on
  /// its boundary edge, n_k = (face_nx, face_ny) the edge's outward unit normal in the
  /// undeformed body. A rock meets the polyline through the face points of each boundary loop,
  /// in the loop's direction (body on the left; `left` and `right` are the neighbours along
  /// it), with the corner V_k = P_k + r t_k (t_k = (-n_y, n_x), along the loop) as a vertex of
  /// its own where the right neighbour does not lie on the same straight line (`flat_joint`
  /// bit 2 says it does; bit 1 the same for the left one). A vertex moves with its pinball (the
  /// centre's velocity plus the element's rotation rate about the centre); a contact at
  /// parameter t of a segment puts (1 - t) of its force on the start vertex's pinball and t on
  /// the end's, with the moment of each vertex's arm from its pinball's centre, so the FE
  /// receives the work the rock does on the surface. docs/design.md, "FE-DEM coupling".
  std::vector<double> face_nx, face_ny;
  std::vector<int> left, right;
  std::vector<std::uint8_t> flat_joint;
  [[nodiscard]] std::size_t size() const { return x.size(); }
  [[nodiscard]] bool polyline() const { return !face_nx.empty(); }
};

/// The boundary of an FE body as moving polylines, for the edge mode: a disc meets
/// the edges themselves (faces and vertices, as a rigid polyline), and the force goes to the
/// edge's end vertices. The coupling sets the vertex positions and velocities before each step.
struct FeEdges {
  std::vector<RigidPolyline> lines;   ///< `boundary` = the FE body (indexes the surfaces)
  std::vector<std::vector<Eigen::Vector2d>> velocity;   ///< per line, per vertex [m/s]
  [[nodiscard]] std::size_t size() const { return lines.size(); }
};

/// The force a disc put on an FE edge: on the body, at `point`, which lies on segment
/// `segment` of line `line` at parameter s in [0, 1] from its start vertex.
struct EdgeForce {
  std::size_t line;
  int segment;
  double s;
  Eigen::Vector2d point;
  Eigen::Vector2d force;
};

/// What an FE body shows the discs: pinballs, or FE edges, and the contact properties of
/// each body's surface.
struct FeContacts {
  Pinballs pinballs;
  FeEdges edges;
  std::vector<ContactProperties> surfaces;   ///< per FE body
  /// Mass behind each pinball [kg] (its element's nodal mass): sizes the dashpots of
  /// pinball-pinball contacts between bodies. Required when the pinballs belong to more than
  /// one body; may be empty otherwise.
  std::vector<double> pinball_mass;
};

/// The force a disc put on a pinball in the last force evaluation.
struct PinballForce {
  std::size_t pinball;
  Eigen::Vector2d point;   ///< contact point, on the pinball's surface [m]
  Eigen::Vector2d force;   ///< on the pinball, i.e. on the FE body [N]
  /// Moment on the pinball about its centre [N m]: arm x force plus the rolling torque. With
  /// `force` it is what the DEM books as work on the body, force . v_centre + moment omega.
  double moment = 0.0;
};

/// The sleep rule (off by default; docs/design.md, "Sleeping discs"). An awake disc whose speed
/// |v| and rim speed |omega| r both stay below `speed` for `time` (under gravity g also with a
/// net force below m |g| / 2 and a net torque M with |M| r / I below |g| / 2: no disc in flight
/// sleeps at the top of its path) falls asleep: its velocity and
/// spin are set to zero (the kinetic energy it still had is booked as DemEnergy::slept) and it is
/// no longer integrated; a contact between two sleeping discs is not evaluated (both are frozen:
/// its force cannot change and moves nothing). A sleeping disc wakes when a neighbour in the
/// Verlet list (an awake disc, a pinball, or an FE edge's vertex) moves faster than
/// `wake_speed`; a disc next to such a neighbour is not still either.
struct SleepParameters {
  bool enabled = false;
  double speed = 0.01;        ///< v_s [m/s]
  double time = 0.1;          ///< T_s [s]
  double wake_speed = 0.02;   ///< v_w [m/s], >= v_s
};

struct DemParameters {
  double normal_stiffness = 0.0;      ///< k_n of one contact [N/m] (already times thickness)
  double tangential_stiffness = 0.0;  ///< k_t [N/m]
  /// k_n of each contact kind [N/m] (dem.stiffness = "materials"; k_t scales with it as
  /// tangential_stiffness / normal_stiffness); empty: normal_stiffness for every contact.
  std::vector<double> pair_stiffness;      ///< rock-rock, n_materials x n_materials
  std::vector<double> boundary_stiffness;      ///< rock-boundary, n_materials x n_boundaries
  std::vector<double> surface_stiffness;   ///< rock-FE body, n_materials x n_bodies
  double dt = 0.0;                    ///< [s]
  std::optional<Eigen::Vector2d> gravity;   ///< [m/s^2]; none = no gravity effect
  double air_drag = 0.0;              ///< [1/s]; 0 = no drag effect
  std::array<double, 4> domain{-1e300, -1e300, 1e300, 1e300};   ///< xmin, ymin, xmax, ymax [m]
  SleepParameters sleep;              ///< off by default
};

/// Energy ledger [J]. Potential energy is measured from the initial state. The balance
/// kinetic + potential + springs + dissipated + removed stays at its initial value.
struct DemEnergy {
  double kinetic = 0.0;          ///< translation + rotation
  double potential = 0.0;        ///< gravity, relative to t = 0
  double spring_normal = 0.0;
  double spring_tangential = 0.0;
  double damping_normal = 0.0;   ///< dissipated by normal dashpots (cumulative)
  double damping_tangential = 0.0;
  double friction = 0.0;         ///< dissipated by sliding
  double rolling = 0.0;          ///< dissipated by rolling resistance
  double drag = 0.0;             ///< dissipated by air drag
  double removed = 0.0;          ///< kinetic + potential carried out by discs that left
  double transferred = 0.0;      ///< work done by the discs on FE bodies through pinballs
  double slept = 0.0;            ///< kinetic energy set to zero as discs fell asleep (cumulative)
  double total() const {
    return kinetic + potential + spring_normal + spring_tangential + damping_normal +
           damping_tangential + friction + rolling + drag + removed + transferred + slept;
  }
  double dissipated() const {
    return damping_normal + damping_tangential + friction + rolling + drag;
  }
};

class DemSystem {
 public:
  /// `materials[k]` are the properties of material k of the discs; `boundaries[b]` of boundary b
  /// (RigidPolyline::boundary indexes it). Throws InputError when discs overlap each other or a
  /// boundary at the start (the message lists the first pairs).
  DemSystem(Discs discs, std::vector<ContactProperties> materials,
            std::vector<RigidPolyline> lines, std::vector<ContactProperties> boundaries,
            DemParameters parameters);
  /// With FE bodies (pinballs or FE edges): `fe.surfaces[b]` are the contact properties of
  /// body b's surface (they govern a disc-pinball or disc-edge contact, as a boundary's do).
  /// Pinballs of one body never touch each other; pinballs of two different bodies do
  /// (pinball-pinball contact, built only when the pinballs belong to more than one body): the
  /// two surfaces' properties combine as two rock materials' do, the dashpots are sized on the
  /// masses behind the two pinballs, and rolling resistance is not applied (the bodies' rotation
  /// is the FE's). Both sides are driven, so the force and moment on each pinball go to its
  /// body through pinball_forces() and the work they do leaves the DEM ledger as `transferred`.
  DemSystem(Discs discs, std::vector<ContactProperties> materials,
            std::vector<RigidPolyline> lines, std::vector<ContactProperties> boundaries,
            DemParameters parameters, FeContacts fe);

  /// Critical step of the stiffest contact on the lightest disc, damping included (normal and
  /// tangential springs, disc-disc and disc-boundary): (2/w)(sqrt(1 + zeta^2) - zeta).
  /// With FE `surfaces` (pinballs or FE edges), also the lightest disc against a node of
  /// mass `node_mass` behind the surface (effective mass m M / (m + M); 0 = rigid).
  static double critical_time_step(const Discs& discs,
                                   const std::vector<ContactProperties>& materials,
                                   const std::vector<ContactProperties>& boundaries,
                                   bool has_boundaries, double k_n, double k_t,
                                   const std::vector<ContactProperties>& surfaces = {},
                                   double node_mass = 0.0);

  /// One step of dt: kick, drift, remove what left the domain, forces, kick. Pinballs must hold
  /// their kinematics at the end of the step (t + dt) when it is called.
  void step();
  /// step() in two parts, for a coupling that solves the interface between them: begin_step()
  /// kicks by half a step, drifts and removes what left the domain (the discs' positions at
  /// t + dt are then final); trial_pinball_forces() may then be called any number of times for
  /// trial pinball kinematics; end_step() evaluates every force with the pinballs as they are
  /// set, kicks and books the ledger. begin_step(); end_step(); is step().
  void begin_step();
  void end_step();
  /// The disc-pinball contacts evaluated at the discs' current positions (between begin_step()
  /// and end_step()) and the pinballs' current kinematics, changing nothing of the state: one
  /// entry per contact. Its forces are those end_step() will apply for the same kinematics.
  struct PinballTrial {
    std::size_t pinball;
    std::size_t disc;
    Eigen::Vector2d force;   ///< on the pinball, i.e. on the FE body [N]
    double moment;           ///< about the pinball's centre [N m]
    Eigen::Vector2d normal;  ///< from the pinball towards the disc
    /// d|normal force| / d(pinball end position along -normal) [N/m]: k_n + c_n / dt, 0 where
    /// the dashpot clip holds the force at 0.
    double slope;
    /// The same for the tangential force along the tangent (-n_y, n_x) while the contact
    /// sticks: k_t + c_t / dt; 0 while it slides.
    double slope_t;
    /// The contact this entry is a share of: the entries of one contact are consecutive and
    /// carry the same `contact` (numbered from 0 in each evaluation) and `key` (the contact's
    /// history key). The contact's force acts on this pinball with the factor `share`, and its
    /// overlap moves with the pinball's end position by the same factor (spheres: one entry,
    /// share 1; the polyline: the two end vertices' pinballs, (1 - t) and t).
    int contact = 0;
    std::uint64_t key = 0;
    double share = 1.0;
    /// The arm from the pinball's centre at which its share acts (the moment of a force f is
    /// arm x f): the Newton step of the interface solve loads the pinball with it.
    Eigen::Vector2d arm = Eigen::Vector2d::Zero();
  };
  /// Whether two PinballTrial keys name the same contact: the same key, or on the polyline the
  /// same disc on two segments that meet (a contact passing a vertex, a merged patch taking
  /// the other segment's key).
  [[nodiscard]] bool same_pinball_contact(std::uint64_t a, std::uint64_t b) const;
  const std::vector<PinballTrial>& trial_pinball_forces();
  /// A disc-pinball contact (PinballTrial::key) that the evaluations until end_step() treat as
  /// apart (the interface solve's way out of a contact that appears and vanishes from one trial
  /// to the next: it then starts at the next step). Cleared by end_step().
  void exclude_pinball_contact(std::uint64_t key);
  /// The entries of the last evaluation (trial or end_step()), one per disc-pinball contact.
  const std::vector<PinballTrial>& pinball_contacts_evaluated() const { return pin_trial_; }

  /// Wall time spent in the parts of step() [s], summed over the steps since timing was turned
  /// on: the contact detection (the neighbour lists: their checks every step and the NBS grid
  /// rebuilds), the contact forces (every law, the force sums and ledger terms) and the rest
  /// (integration, removal of escaped discs, energies, sleep rule).
  struct PhaseTimes {
    double detection = 0.0, forces = 0.0, integration = 0.0;
  };
  /// Off by default (then nothing is timed); turning it on or off resets the sums.
  void set_phase_timing(bool on) {
    time_phases_ = on;
    step_s_ = forces_s_ = detection_s_ = 0.0;
  }
  PhaseTimes phase_times() const {
    return {detection_s_, forces_s_ - detection_s_, step_s_ - forces_s_};
  }

  /// Pinball kinematics, for the coupling to set before each step (sizes must not change).
  Pinballs& pinballs() { return pinballs_; }
  const Pinballs& pinballs() const { return pinballs_; }
  /// Forces on the pinballs from the last force evaluation (at the end of the last step).
  const std::vector<PinballForce>& pinball_forces() const { return pinball_forces_; }
  /// FE edges, for the coupling to move before each step (sizes must not change).
  FeEdges& fe_edges() { return edges_; }
  /// Forces on the FE edges from the last force evaluation.
  const std::vector<EdgeForce>& edge_forces() const { return edge_forces_; }

  const Discs& discs() const { return discs_; }
  const std::vector<int>& ids() const { return ids_; }   ///< original index of each disc
  double time() const { return time_; }
  long steps() const { return steps_; }
  const DemEnergy& energy() const { return energy_; }
  double initial_energy() const { return initial_energy_; }
  /// |total - initial| / (largest kinetic + springs + dissipated seen), the ledger's closure.
  double relative_balance_error() const;
  double energy_scale() const { return energy_scale_; }   ///< denominator of the error [J]
  int removed_count() const { return removed_count_; }
  std::size_t n_contacts() const {
    return (history_keyed_ ? pair_history_.size() : pair_contacts_) + boundary_history_.size() +
           pin_history_.size() + pin_pin_history_.size();
  }
  double max_speed() const;   ///< [m/s] of the discs in the domain
  long neighbour_rebuilds() const { return neighbour_rebuilds_; }   ///< grid searches so far
  std::size_t listed_pairs() const { return pairs_.size(); }   ///< disc pairs in the Verlet list
  const DemParameters& parameters() const { return parameters_; }
  /// Discs asleep now (0 when the sleep rule is off).
  std::size_t sleeping_count() const;
  /// Whether disc i is asleep.
  bool asleep(std::size_t i) const { return !asleep_.empty() && asleep_[i] != 0; }
  /// Switches the sleep rule on (or off) from the next step on, every disc awake (a sleeping
  /// one wakes from rest, as by the rule) and not yet still; for a benchmark or a test that settles a pile first. Throws InputError when a
  /// threshold is not positive or wake_speed < speed.
  void set_sleep(const SleepParameters& sleep);
  /// The effects built: "dem_contacts", "rigid_boundaries", "gravity", "friction",
  /// "rolling_resistance", "air_drag", "fe_body_contacts" (pinball-pinball between FE
  /// bodies) and "sleeping" (the sleep rule), each only when the scene calls for it.
  std::vector<std::string> effects() const;

  /// Checkpoints (core/dem/dem_state.cpp): every member that carries state from one step to
  /// the next, bitwise. restore_state() expects a system built from the same scene and throws
  /// InputError (through CheckpointReader) when the saved state does not fit it.
  void save_state(CheckpointWriter& out) const;
  void restore_state(CheckpointReader& in);

 private:
  // ---- Types shared by the parts.
  struct History {
    std::uint64_t key;
    Eigen::Vector2d spring;
  };
  /// What a contact did in the last force evaluation, for the dissipation ledger.
  struct ContactRecord {
    std::size_t i = 0, j = 0;        ///< j = kNoDisc for a boundary or pinball contact
    bool driven = false;             ///< against a pinball or an FE edge (a moving body)
    bool both_driven = false;        ///< pinball-pinball: i and j are pinballs of two bodies
    /// Of the body's contact point (pinball-pinball: of j's point less i's point) [m/s].
    Eigen::Vector2d surface_velocity = Eigen::Vector2d::Zero();
    double surface_omega = 0.0;      ///< rotation rate of the body's surface there [rad/s]
    Eigen::Vector2d force = Eigen::Vector2d::Zero();   ///< total contact force on disc 2 [N]
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();
    double r1 = 0.0, r2 = 0.0;       ///< contact arms along the normal [m]
    double damping_normal = 0.0;     ///< f_n - k_n delta [N]
    Eigen::Vector2d tangential_force = Eigen::Vector2d::Zero();   ///< on disc 2 [N]
    double rolling_torque = 0.0;     ///< on disc 2 [N m]
  };
  static constexpr std::size_t kNoDisc = static_cast<std::size_t>(-1);
  /// What a disc-disc contact did, for the ledger: the terms of ContactRecord that such a
  /// contact needs (the arms along the normal are the two radii, which the ledger reads from
  /// the discs). 56 bytes instead of 160: on a pile of a million discs every record is written
  /// and read back from memory once per step.
  struct PairRecord {
    std::uint32_t i = 0, j = 0;
    double nx = 0.0, ny = 0.0;             ///< normal, from i towards j
    double damping_normal = 0.0;           ///< f_n - k_n delta [N]
    double tx = 0.0, ty = 0.0;             ///< tangential force on j [N]
    double rolling_torque = 0.0;           ///< on j [N m]
  };
  /// The force of one listed disc pair in the last evaluation (zero when apart): on disc j
  /// (disc i takes the opposite), and the torques on i (torque[0]) and j (torque[1]).
  struct PairForce {
    double fx = 0.0, fy = 0.0;
    double torque[2] = {0.0, 0.0};
  };
  /// What one chunk of listed pairs produced (see disc_pair_forces).
  struct PairChunk {
    std::vector<PairRecord> records;
    std::size_t contacts = 0;   ///< pairs in contact
    double spring_normal = 0.0, spring_tangential = 0.0, released = 0.0;
    /// The chunk's sliding loss [J] and its share of the tangential dashpot's loss that does not
    /// need the full-step velocities: -(change of spring energy + sliding loss) [J].
    double friction = 0.0, tangential_fixed = 0.0;
  };
  /// The spring energies summed over one force evaluation [J].
  struct SpringSums {
    double normal = 0.0, tangential = 0.0;
  };
  /// Loops over discs run on threads only above this many discs (below, a parallel region
  /// costs more than it saves; the results are the same either way).
  static constexpr long kParallelDiscs = 4096;
  struct LedgerSums {
    double transferred = 0.0, damping_normal = 0.0, friction = 0.0, damping_tangential = 0.0,
           rolling = 0.0;
  };

  // ---- Construction and laws (dem_system.cpp).
  ContactLaw law_for_pair(int mat_a, int mat_b) const;
  ContactLaw law_for_boundary(int mat, int boundary) const;
  ContactLaw law_of_surface(const ContactProperties& surface, double k_n) const;
  /// `law` with the normal stiffness k_n and k_t = k_n tangential_stiffness / normal_stiffness;
  /// with r_t > 0 (R_t) the tangential spring that returns it, undamped
  /// (tangential_stiffness_ratio_for_restitution).
  ContactLaw with_stiffness(ContactLaw law, double k_n, double r_t) const;
  /// k_n of a contact kind: table[index], or the scene's normal_stiffness without a table.
  double kind_stiffness(const std::vector<double>& table, std::size_t index) const;
  /// The law of disc `disc` against FE body `body`.
  const ContactLaw& surface_law(std::size_t disc, int body) const {
    return surface_laws_[static_cast<std::size_t>(discs_.material[disc]) * surfaces_.size() +
                         static_cast<std::size_t>(body)];
  }
  /// The time step, the discs' materials, the polylines' boundaries, the stiffness tables.
  void check_inputs() const;
  /// The pinball and driven-edge arrays: sizes, neighbours, bodies; pin_reach_.
  void check_fe_contacts();
  /// The laws of the FE bodies' surfaces against the rocks and against each other.
  void build_surface_laws();
  void check_initial_overlaps();

  // ---- Stepping (dem_system.cpp).
  void step_parts();   ///< the body of step()
  void step_begin_parts();
  void step_end_parts();
  void remove_escaped();
  /// kick(i) for every disc and the sums of disc_energy after it, in one pass.
  template <class Kick>
  std::pair<double, double> kick_and_sum(Kick&& kick);

  // ---- Forces (dem_forces.cpp).
  /// All forces; `trial`: only the disc-pinball contacts into pin_trial_, nothing changed.
  void compute_forces(bool trial = false);
  /// The accumulators at zero, plus gravity and air drag.
  void reset_forces();
  /// The disc-disc contacts of the Verlet list, on one thread or on threads (the same bits).
  void disc_pair_forces(SpringSums& springs);
  void disc_pair_forces_threaded(std::size_t n_chunks, bool fold_reset);
  /// The listed pairs of chunk c: each contact's law, spring and record, handed to `emit`.
  template <class Emit>
  void pair_chunk(std::size_t c, PairChunk& out, Emit&& emit);
  /// The disc-polyline contacts of `candidates`: rigid boundaries (no `velocity`) or driven
  /// edges (their vertex velocities, and `forces` for the body).
  template <class LawOf>
  void polyline_forces(const std::vector<RigidPolyline>& lines,
                       const std::vector<std::pair<std::size_t, std::size_t>>& candidates,
                       const std::vector<std::vector<Eigen::Vector2d>>* velocity,
                       std::vector<History>& history, std::vector<History>& next_history,
                       LawOf&& law_of, std::vector<EdgeForce>* forces, SpringSums& springs);
  /// The ledger's record of a contact of disc i against a surface (j = kNoDisc).
  static ContactRecord surface_record(std::size_t i, const ContactState& c, const ContactForce& f);
  /// Pinball-pinball contacts between bodies (part of compute_forces).
  [[gnu::noinline]] void body_contacts(SpringSums& springs);

  // ---- Disc-pinball contacts (dem_pinballs.cpp).
  /// The disc-pinball contacts into pin_trial_ and, when `commit`, their forces, records,
  /// history and energies.
  void pinball_contacts(bool commit, SpringSums& springs);
  void sphere_pinball_contacts(bool commit, SpringSums& springs);
  /// The sphere pinballs' overlaps and damping shares (pin_overlap_, pin_share_).
  void sphere_pinball_shares();
  void polyline_pinball_contacts(bool commit, SpringSums& springs);
  /// One polyline contact of disc i (centre `centre`) found as `bc`: false when apart.
  bool polyline_pinball_contact(bool commit, std::size_t i, const Eigen::Vector2d& centre,
                                const BoundaryContact& bc, std::uint64_t key,
                                const Eigen::Vector2d& prev, int& contact, SpringSums& springs);
  /// pin_spring_ for pin_found_ from a disc's springs h[h0, h1); `release` takes those left.
  template <class Release>
  void match_polyline_springs(const std::vector<History>& h, std::size_t h0, std::size_t h1,
                              Release&& release);
  /// One disc-pinball contact's law (cs holds the kinematics, r1 and the spring): the force,
  /// (when `commit`) the energy terms, and the interface solve's slopes.
  ContactForce driven_contact(bool commit, const ContactLaw& law, ContactState& cs,
                              std::size_t i, double omega_surface, SpringSums& springs,
                              double& slope, double& slope_t);
  /// The polyline surface (Pinballs): segment s of pinball k is 2 k (from P_k) and, at a
  /// corner, 2 k + 1 (from V_k). Its end points and their pinballs; false when k has no such
  /// segment.
  bool pin_segment(int s, Eigen::Vector2d& a, Eigen::Vector2d& b, std::size_t& pa,
                   std::size_t& pb) const;
  /// The segment that ends where segment s starts (-1: none).
  int pin_previous_segment(int s) const;
  /// Contacts of disc i with the segments of the pinballs pin_pairs_[q0, q1) (the disc's
  /// candidates), by the rules of a rigid polyline (faces; a vertex where no neighbouring face
  /// touches; one contact per patch), in ascending segment order; BoundaryContact::segment is
  /// the pinball segment.
  void pin_polyline_contacts(std::size_t i, std::size_t q0, std::size_t q1,
                             std::vector<BoundaryContact>& out) const;

  // ---- Neighbour list (dem_neighbours.cpp).
  void refresh_neighbours();
  /// The grid search: disc pairs and (disc, pinball) couples closer than `margin`.
  void find_neighbours(double margin);
  /// The disc-polyline couples within the skin, in (disc, line) order.
  void polyline_candidates(const std::vector<RigidPolyline>& lines,
                           std::vector<std::pair<std::size_t, std::size_t>>& out);
  /// Fills disc_pairs_start_ / disc_pairs_ from pairs_.
  void index_pairs_by_disc();
  /// The disc-disc history of the list, by key (the pairs in contact).
  void keyed_pair_history(std::vector<History>& out) const;
  /// Places pair_history_ into the list just built (pair_spring_, pair_touching_), releasing the
  /// spring energy of keys no longer listed; pair_history_ is then empty.
  void place_pair_history();

  // ---- Checkpoint reading (dem_state.cpp): restore_state's parts, in the stream's order.
  /// One list of springs by key.
  static void read_history(CheckpointReader& in, std::vector<History>& h);
  /// The disc arrays and ids, refused unless of one length.
  void restore_discs(CheckpointReader& in);
  /// The Verlet lists, the positions of their last build and the disc and boundary springs.
  void restore_neighbours(CheckpointReader& in);
  /// The pinballs' kinematics, pairs, springs and last forces, refused unless the scene's count.
  void restore_pinballs(CheckpointReader& in);
  /// The driven edges' geometry, candidates, springs, last forces and reference positions.
  void restore_edges(CheckpointReader& in);
  /// The spring and damping figures, clock, counters, ledger and the sleep rule's state.
  void restore_ledger(CheckpointReader& in);
  /// Refuses (through `in`) the restored indices the engine would follow out of range.
  void check_restored_indices(CheckpointReader& in) const;

  // ---- Sleep rule (dem_sleep.cpp).
  /// The sleep rule after a step (see SleepParameters): wakes, wake force fix-up, falls asleep.
  void update_sleep();
  /// Wakes the discs in waking_ (state 2): adds the forces of their contacts with other
  /// sleepers, skipped by the force evaluation, and marks them awake and not still.
  void wake_marked();

  // ---- Energy ledger (dem_ledger.cpp).
  void account_dissipation();
  /// The ledger terms of chunk g's disc-disc records, and of the other contacts' records.
  void pair_group_ledger(std::size_t g, LedgerSums& e) const;
  void surface_ledger(LedgerSums& e) const;
  /// Velocity of disc k's material point at `arm` from its centre [m/s].
  Eigen::Vector2d contact_point_velocity(std::size_t k, const Eigen::Vector2d& arm) const;
  /// Kinetic and potential energy from the discs, or from `sums` (kinetic, potential) when
  /// step() has summed them in its second-kick pass.
  void update_energy_after_step(const std::pair<double, double>* sums = nullptr);

  Discs discs_;
  std::vector<int> ids_;
  std::vector<ContactProperties> materials_;
  std::vector<RigidPolyline> lines_;
  std::vector<ContactProperties> boundaries_;
  DemParameters parameters_;
  std::vector<ContactLaw> pair_laws_;   ///< n_materials x n_materials
  std::vector<ContactLaw> boundary_laws_;   ///< n_materials x n_boundaries
  bool friction_on_ = false, rolling_on_ = false;

  CellGrid grid_;
  std::vector<DiscPair> pairs_;   ///< Verlet list: pairs closer than the skin at the last build
  std::vector<PairForce> pair_force_;   ///< per listed pair
  std::vector<PairChunk> chunks_;
  std::vector<LedgerSums> ledger_chunks_;
  /// [first, last) of each chunk's records in pair_records_ (one-thread evaluation).
  std::vector<std::pair<std::size_t, std::size_t>> record_groups_;
  bool records_threaded_ = false;   ///< the pair records are in chunks_, not in pair_records_
  /// Pairs of each disc, in pair order (CSR): entries pair index x 2, + 1 where the disc is j.
  std::vector<std::uint32_t> disc_pairs_start_, disc_pairs_, cursor_scratch_;
  std::vector<std::pair<std::size_t, std::size_t>> boundary_candidates_;   ///< (disc, polyline)
  /// Per chunk of discs: the (disc, polyline) couples of the threaded candidate search.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> candidate_chunks_;
  DiscArray<double> x_ref_, y_ref_;   ///< positions at the last build
  double skin_ = 0.0;                   ///< [m], a quarter of the smallest radius
  bool neighbours_stale_ = true;
  /// Set by step()'s drift pass for the next refresh_neighbours: 1 a disc moved by more than half
  /// the skin, 0 none did, -1 not asked (refresh_neighbours then checks itself).
  int moved_hint_ = -1;
  long neighbour_rebuilds_ = 0;
  /// Disc-disc contact history in place along the Verlet list: the tangential spring of each
  /// listed pair (zero when it is not in contact) and whether it was in contact at the last
  /// evaluation; pair_contacts_ of them were.
  std::vector<Eigen::Vector2d> pair_spring_;
  std::vector<std::uint8_t> pair_touching_;
  std::size_t pair_contacts_ = 0;
  /// The same history by key (pair_key, ascending), while the list cannot hold it: from the
  /// start, or a restored state, or discs removed (indices renamed), to the next list build.
  std::vector<History> pair_history_;
  bool history_keyed_ = true;
  std::vector<History> boundary_history_, next_boundary_history_;
  std::vector<BoundaryContact> boundary_contacts_;
  Pinballs pinballs_;
  std::vector<ContactProperties> surfaces_;
  std::vector<ContactLaw> surface_laws_;   ///< n_materials x n_bodies (the body's surface governs)
  std::vector<DiscPair> pin_pairs_;     ///< (disc, pinball) candidates, sorted
  std::vector<History> pin_history_, next_pin_history_;
  std::vector<double> pin_overlap_, pin_share_;   ///< per listed disc-pinball pair, scratch
  /// Polyline surface: how far from pinball k's centre its segments reach (the grid's radius).
  std::vector<double> pin_reach_;
  std::vector<BoundaryContact> pin_found_;   ///< scratch
  std::vector<Eigen::Vector2d> pin_spring_;
  std::vector<char> pin_spring_used_, pin_matched_;
  std::vector<PinballTrial> pin_trial_;
  std::vector<std::uint64_t> pin_excluded_;   ///< pair keys, until end_step()
  double trial_released_ = 0.0;   ///< released by a trial's list rebuild, booked at end_step
  std::vector<PinballForce> pinball_forces_;
  bool multi_body_ = false;             ///< pinballs of more than one body: they touch
  std::vector<double> pinball_mass_;
  std::vector<ContactLaw> body_pair_laws_; ///< n_bodies x n_bodies
  std::vector<DiscPair> pin_pin_pairs_; ///< (pinball, pinball) of two bodies, sorted
  std::vector<History> pin_pin_history_, next_pin_pin_history_;
  FeEdges edges_;
  std::vector<std::pair<std::size_t, std::size_t>> edge_candidates_;   ///< (disc, line)
  std::vector<History> edge_history_, next_edge_history_;
  std::vector<EdgeForce> edge_forces_;
  std::vector<std::vector<Eigen::Vector2d>> edge_ref_;   ///< vertices at the last list build
  std::vector<double> px_ref_, py_ref_, cx_, cy_, cr_;
  std::vector<DiscPair> all_pairs_;
  /// The parts of the records' tangential ledger that need no velocity, summed as the
  /// contacts are evaluated (as each chunk of disc pairs sums its own): sliding loss, and
  /// -(change of the tangential spring energy + sliding loss) [J].
  double records_friction_ = 0.0, records_fixed_ = 0.0;
  std::vector<ContactRecord> records_;   ///< boundary, edge and pinball contacts
  std::vector<PairRecord> pair_records_;  ///< disc-disc contacts (one-thread evaluation)
  double released_spring_energy_ = 0.0;
  /// The normal dashpots' work of the last step, dt times their power at its end: half of it is
  /// booked with that step, half with the next (account_dissipation).
  double damping_normal_last_ = 0.0;
  /// Sleep state per disc (sized only when the rule is on): 0 awake, 1 asleep, 2 waking (only
  /// inside update_sleep); and the time each has been still [s].
  std::vector<std::uint8_t> asleep_;
  std::vector<double> still_;
  std::vector<std::size_t> waking_;   ///< scratch of update_sleep

  double time_ = 0.0;
  long steps_ = 0;
  int removed_count_ = 0;
  DemEnergy energy_;
  bool time_phases_ = false;
  /// With set_phase_timing: wall time in step(), in compute_forces() (with the detection) and
  /// in refresh_neighbours() [s].
  double step_s_ = 0.0, forces_s_ = 0.0, detection_s_ = 0.0;
  double initial_energy_ = 0.0;
  double energy_scale_ = 0.0;
  double initial_potential_ = 0.0;
  double r_max_ = 0.0;
};

}  // namespace iw

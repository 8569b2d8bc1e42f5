// A scene as plain data in SI units: what the loader (core/io/scene_loader) produces from a
// TOML file after validation, and what meshing and the analyses consume. No behaviour here.
// The file format is documented key by key in docs/scene-format.md.
#pragma once

#include "core/fem/body_options.h"   // PlaneModel, MassModel
#include "core/time/time_function.h"  // TimeFunctionSpec

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace iw {

struct MaterialSpec {
  std::string name;
  double youngs_modulus = 0.0;   ///< E [Pa]
  double poisson_ratio = 0.0;    ///< nu [-], in [0, 0.5)
  double density = 0.0;          ///< rho [kg/m^3]
  /// Structural damping ratio zeta [-]: Rayleigh damping with zeta at the body's first two
  /// modes (docs/design.md, "Structural damping"); 0 = none. Concrete: 0.05.
  double damping_ratio = 0.0;
};

enum class GeometryType { rectangle, trapezoid, msh_file };
enum class VerticalFace { back, impact, none };

struct GeometrySpec {
  GeometryType type = GeometryType::rectangle;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< bottom-left corner [m]
  // rectangle
  double width = 0.0;        ///< [m]
  double height = 0.0;       ///< [m] (rectangle and trapezoid)
  bool structured = false;   ///< rectangle only: transfinite (regular) triangulation
  // trapezoid wall: impact face on the left (x = origin.x at the base), back face on the right
  double base_width = 0.0;   ///< [m]
  double top_width = 0.0;    ///< [m]
  VerticalFace vertical = VerticalFace::back;  ///< which face is vertical; none = both battered
  // msh file (Gmsh v4 ASCII or binary); physical groups become named sets
  std::string file;          ///< path, resolved against the scene file's folder
  // sizing: exactly one of the two is > 0 for generated geometry
  double element_size = 0.0;   ///< target edge length [m]
  int element_count = 0;       ///< target number of elements (hit within 10 %)
};


struct BodySpec {
  std::string name;
  std::string material;          ///< name of a MaterialSpec
  double thickness = 1.0;        ///< [m] out of plane
  PlaneModel plane = PlaneModel::stress;
  int order = 1;                 ///< 1 = T3, 2 = T6
  MassModel mass = MassModel::consistent;
  GeometrySpec geometry;
};

struct SupportSpec {
  std::string body;
  std::string set;               ///< node set or edge set name of the body's mesh
  bool fix_x = false;
  bool fix_y = false;
  /// `type = "frictional"`: the set is a flat base standing on unilateral Winkler springs with
  /// Coulomb friction instead of fixed DOFs (core/fem/foundation.h; docs/scene-format.md).
  bool frictional = false;
  double friction = 0.0;                 ///< mu of the base [-]
  double subgrade_modulus = 0.0;         ///< k_v: base pressure per settlement [Pa/m]
  double shear_subgrade_modulus = 0.0;   ///< k_h [Pa/m]; 0 = k_v
  double base_damping_ratio = 0.05;      ///< of each base spring on its node's mass [-]
};


enum class LoadType { point, edge_pressure, gravity };

struct LoadSpec {
  LoadType type = LoadType::point;
  std::string body;
  // point: applied at a node set with one node (`set`) or at a coordinate (`at`), where it is
  // shared among the nodes of the element containing the point by the shape functions.
  std::string set;                       ///< point: node set; edge_pressure: edge set
  std::optional<Eigen::Vector2d> at;     ///< point: location [m]
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  ///< point: total force [N] (whole thickness)
  double pressure = 0.0;   ///< edge_pressure: [Pa], positive pushes into the body (along -n)
  Eigen::Vector2d acceleration = Eigen::Vector2d(0.0, -9.81);  ///< gravity [m/s^2]
  TimeFunctionSpec time;
};

/// Rayleigh damping C = a0 M + a1 K. Given directly, or from two (frequency, ratio) targets.
struct DampingSpec {
  bool enabled = false;
  double a0 = 0.0;   ///< [1/s]
  double a1 = 0.0;   ///< [s]
  // when the scene gives targets, the loader stores them here and a0, a1 are derived from them
  double f1 = 0.0, zeta1 = 0.0, f2 = 0.0, zeta2 = 0.0;   ///< [Hz], [-]
  bool from_targets = false;
};

struct StaticAnalysisSpec {
  bool enabled = false;
};

struct ModalAnalysisSpec {
  bool enabled = false;
  int n_modes = 6;
};

struct TransientAnalysisSpec {
  bool enabled = false;
  double duration = 0.0;   ///< [s]
  double dt = 0.0;         ///< [s]
  double theta1 = 0.5;     ///< SS22 parameter, [0.5, 1]
  double theta2 = 0.5;     ///< SS22 parameter, theta2 >= theta1 for unconditional stability
  bool static_start = false;   ///< start in static equilibrium under the loads at t = 0
};

struct ProbeSpec {
  std::string name;
  std::string set;                     ///< a node set holding one node, or
  std::optional<Eigen::Vector2d> at;   ///< a point inside the body [m]
  // added last so that positional initializers elsewhere keep working
  std::string body;                    ///< the body it reads (default: the only body)
};

struct SectionSpec {
  std::string name;   ///< output name
  std::string set;    ///< supported edge set: N, V, M from the reactions on it
  std::string body;   ///< the body whose set it is (default: the only body)
};

struct OutputSpec {
  std::vector<double> snapshots;   ///< [s], within [0, duration]
  std::vector<ProbeSpec> probes;
  std::vector<SectionSpec> sections;
  int probe_every = 1;             ///< record probes every N steps
  /// FE-DEM scenes: record the coupling load on the wall (/interface_loads in results.h5), the
  /// mean over every `interface_loads_every` FE steps.
  bool interface_loads = false;
  int interface_loads_every = 1;
};

// ------------------------------------------------------------------------------ DEM (rocks)

/// Contact properties of a rock material (rock-rock contacts mix two materials: geometric mean
/// of the restitutions, the smaller friction and rolling coefficients).
struct RockMaterialSpec {
  std::string name;
  double rho = 2600.0;              ///< density [kg/m^3]
  // The contact parameters, named as the scene's keys are (docs/scene-format.md).
  double e_n = 0.5;                 ///< normal restitution in (0, 1]
  double e_t = 0.9;                 ///< tangential restitution of the spring-dashpot in (0, 1]
  double mu = 0.5;                  ///< sliding friction >= 0
  double rolling_resistance = 0.0;  ///< mu_r >= 0 [-]: resisting torque mu_r r F_n (0 = off)
  /// The tangential restitution of the rock's centre in [1/3, 1] (instead of e_t); 0 = not
  /// given.
  double R_t = 0.0;
  /// Elastic constants for dem.stiffness = "materials" (`E`, `nu`): 0 = not given.
  double youngs_modulus = 0.0;      ///< [Pa]
  double poisson_ratio = 0.25;
};

/// One disc given explicitly.
struct DiscSpec {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();   ///< [m]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();   ///< [m/s]
  double angular_velocity = 0.0;                        ///< [rad/s], counter-clockwise
  double radius = 0.0;                                  ///< [m]
  std::string material;
};

/// A zone packed with discs (meshing/packing): exactly `count` discs or up to a solid fraction.
struct RockSourceSpec {
  std::vector<Eigen::Vector2d> polygon;   ///< [m]
  int count = 0;
  double target_fraction = 0.0;
  double r_min = 0.0, r_max = 0.0;        ///< [m] uniform radius distribution, or
  std::vector<double> grading_radius;     ///< [m] ascending
  std::vector<double> grading_passing;    ///< [-] cumulative fraction by count, ends at 1
  unsigned seed = 1;
  std::string material;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();   ///< initial velocity of every disc [m/s]
};

/// A rigid polyline (ground, slope profile, box wall): open unless `closed`.
struct BoundarySpec {
  std::string name;
  std::vector<Eigen::Vector2d> points;   ///< >= 2 [m]
  bool closed = false;
  // The contact parameters against a rock, named as the scene's keys are.
  double e_n = 0.5;
  double e_t = 0.9;
  double mu = 0.5;
  double rolling_resistance = 0.0;
  double R_t = 0.0;   ///< 0 = not given: e_t
  /// Elastic constants for dem.stiffness = "materials": 0 = a rigid boundary.
  double youngs_modulus = 0.0;           ///< [Pa]
  double poisson_ratio = 0.25;
};

struct DemSpec {
  bool enabled = false;                  ///< true when the scene has discs or sources
  double thickness = 1.0;                ///< out-of-plane disc thickness t [m]
  /// What a disc stands for (`rocks`; docs/design.md, "What a 2D rock stands for"): false, a
  /// row of rocks along the thickness (a cylinder, mass rho pi r^2 t); true, one block (a
  /// sphere of the disc's radius) whose load the wall spreads over `effective_width` b: mass
  /// rho (4/3) pi r^3 t / b, inertia (2/5) m r^2.
  bool blocks = false;
  double effective_width = 0.0;          ///< b [m], blocks only
  std::vector<RockMaterialSpec> materials;
  std::vector<DiscSpec> discs;
  std::vector<RockSourceSpec> sources;
  std::vector<BoundarySpec> boundaries;
  // normal stiffness: given [N/m per m of thickness], or auto from a target overlap
  bool stiffness_auto = true;
  /// "materials": k_n of each contact kind from the bodies' E and nu, the Hertz line contact's
  /// linear equivalent at the impact speed (docs/design.md, "Contact stiffness from the
  /// materials"); stiffness_auto is then false.
  bool stiffness_materials = false;
  double stiffness = 0.0;                ///< k_n [N/m per m thickness] when given
  double max_overlap = 0.01;             ///< auto: target max overlap / radius [-]
  double impact_speed = 0.0;             ///< auto: [m/s]; 0 = from the drop height under gravity
  double tangential_stiffness_ratio = 2.0 / 7.0;   ///< k_t / k_n [-]
  double air_drag = 0.0;                 ///< viscous drag rate c [1/s]: F = -c m v (0 = off)
  // time step
  bool dt_auto = true;
  double dt = 0.0;                       ///< [s] when not auto
  double safety = 0.2;                   ///< dt = safety * dt_crit when auto, in (0, 1]
  bool allow_unstable = false;           ///< a dt above dt_crit is then a warning, not an error
  // what leaves the domain is counted and removed; the domain is the box around the boundaries
  // and the initial discs grown by `domain_margin` unless given
  std::optional<std::array<double, 4>> domain;   ///< xmin, ymin, xmax, ymax [m]
  double domain_margin = 5.0;            ///< [m]
  double energy_tolerance = 0.05;        ///< stop when energy is created beyond this fraction
  // sleeping discs (off by default; DemSystem's SleepParameters)
  bool sleep = false;
  double sleep_speed = 0.01;             ///< v_s [m/s]
  double sleep_time = 0.1;               ///< T_s [s]
  double wake_speed = 0.02;              ///< v_w [m/s]; default 2 v_s
};

// ------------------------------------------------------------------------- FE-DEM coupling

/// How discs meet an FE body. pinballs: massless discs embedded in the boundary elements
/// (Teixeira et al., section 4). edges: the discs meet the boundary edges themselves (smooth, no bumps).
enum class CouplingMode { pinballs, edges };

/// Built when a scene has both FE bodies and discs.
struct CouplingSpec {
  bool enabled = false;
  CouplingMode mode = CouplingMode::pinballs;
  int pinballs_per_edge = 2;        ///< pinballs on each boundary edge, >= 1
  /// What a rock meets of the pinballs: the polyline through their face points on the
  /// boundary edges ("polyline", the default; Pinballs::face_nx) or their spheres ("spheres",
  /// the pinballs of Teixeira et al.).
  bool pinball_spheres = false;
  int substeps = 0;                 ///< DEM steps per FE step n (dt = DT / n); 0 = auto
  // The contact parameters of the body's surface against a rock, named as the scene's keys are.
  double e_n = 0.5;
  double e_t = 0.9;
  double mu = 0.5;
  double rolling_resistance = 0.0;
  double R_t = 0.0;   ///< 0 = not given: e_t
  int critical_nodes = 3;           ///< K nodes with the highest peak von Mises, reported
  /// Lockstep pinball coupling: the interface solved within each step ("solved", the default)
  /// or the pinballs' end predicted from the FE state at its start ("predicted", the scheme
  /// the substeps and the edge mode use; docs/design.md, "FE-DEM coupling").
  bool interface_solve = true;
};

// ------------------------------------------------------------------------------ design

/// The designer's inputs for the design checks (`[design]`; standards/ evaluates them). Names
/// are checked by the loader; optional factors left unset take the code's defaults.
struct DesignSpec {
  bool enabled = false;
  std::string code = "nbr11682";      ///< "nbr11682" | "uni11211-4"
  std::string risk_life = "high";     ///< "high" | "medium" | "low"
  std::string risk_property = "high";
  std::string concrete = "C30/37";    ///< EN 1992-1-1 class
  double gamma_c = 1.4;
  double base_friction = 0.6;
  std::optional<double> factor_overturning, factor_sliding;
  double freeboard = 0.5;             ///< [m]
  double design_volume = 0.0;         ///< [m3 per m of wall]
  double storage_factor = 1.0;
  double service_life_years = 50.0;
  double block_volume = 0.0;          ///< [m3] UNI design block
  double unit_weight = 26e3;          ///< [N/m3]
  double gamma_dp = 1.10, gamma_vol = 1.10, gamma_gamma = 1.0, gamma_tr = 1.10;
  double energy_capacity = 0.0;       ///< [J]
  // The wall as a rigid block (docs/design-checks.md, "Stability").
  double allowed_slide = 0.025;       ///< [m] under the impacts
  double allowed_rotation = 0.01;     ///< [rad] rocking under the impacts
  double bearing_capacity = 0.0;      ///< [Pa] ultimate base pressure (0 = not checked)
  std::optional<double> factor_bearing;
};

/// Concrete classes the loader accepts for design.concrete (EN 1992-1-1 table 3.1).
inline constexpr const char* kConcreteClasses[] = {"C20/25", "C25/30", "C30/37", "C35/45",
                                                   "C40/50", "C45/55", "C50/60"};

struct Scene {
  std::string source_path;   ///< the file it came from ("<string>" when parsed from text)
  std::string source_text;   ///< the exact text read (stored in the results for provenance)
  std::string sha256;        ///< of source_text, hex, plus the --set overrides applied
  std::vector<std::string> overrides;   ///< the --set key=value pairs applied, in order
  std::string title;
  std::vector<MaterialSpec> materials;
  std::vector<BodySpec> bodies;
  std::vector<SupportSpec> supports;
  std::vector<LoadSpec> loads;
  DampingSpec damping;
  StaticAnalysisSpec static_analysis;
  ModalAnalysisSpec modal;
  TransientAnalysisSpec transient;
  OutputSpec output;
  DemSpec dem;
  CouplingSpec coupling;
  DesignSpec design;
  /// Gravity on the discs (the `[gravity]` table); FE bodies take gravity as a load.
  std::optional<Eigen::Vector2d> gravity;   ///< [m/s^2]
  /// The accuracy preset (core/sim/accuracy.h), empty when DT is given ("custom"). With a
  /// preset, transient.dt is 0 until resolve_accuracy sets it from the mesh.
  std::string accuracy;

  const MaterialSpec& material(const std::string& name) const;   ///< throws InputError
};

}  // namespace iw

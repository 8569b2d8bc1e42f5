// `impactwall export RUN_DIR --format calculix -o DIR`: the wall of a run as a CalculiX (Abaqus
// style) keyword deck, DIR/wall.inp, loaded by the interface load the run recorded
// (output.interface_loads), so that its stresses can be checked in an independent FE code.
// What the deck holds and how to run it: docs/calculix.md.
#pragma once

#include "core/fem/mesh.h"
#include "core/results/results_reader.h"
#include "core/scene/scene.h"

#include <string>
#include <vector>

namespace iw {

/// The formats `impactwall export --format` knows.
inline constexpr const char* kExportFormats[] = {"calculix"};

struct CalculixOptions {
  /// One *STATIC step with the scene's loads at full magnitude (time functions not applied),
  /// as impactwall's static analysis; no transient, no interface load needed.
  bool static_step = false;
  /// Elements (0-based, as in results.h5) whose integration-point stresses go to the .dat at
  /// every increment (*EL PRINT), and nodes whose displacements do (*NODE PRINT). Empty: the
  /// elements holding the scene's probes (a node probe: every element at that node) and the
  /// probe nodes.
  std::vector<int> print_elements, print_nodes;
  /// Also the fields, *NODE FILE U and *EL FILE S, to the .frd (a static step always has them).
  bool frd = false;
  /// Output every N increments: CalculiX has one output frequency for the .dat and the .frd.
  int every = 1;
  /// Start the transient step at t = 0 even when the wall rests until the first interface load
  /// (no loads of its own, or a static start under constant ones); otherwise the deck starts
  /// at that load: the same state, fewer increments.
  bool from_zero = false;
  /// CalculiX's increment as this many of the run's FE steps (1: the run's DT), for a long
  /// record: the table of the interface load is the same, the time integration coarser.
  int increment_steps = 1;
  /// CalculiX solves impactwall's own discrete model (T3 meshes only; InputError on T6):
  /// - each T3 is a CPE6 / CPS6 whose mid-edge nodes are tied to its corners (*EQUATION,
  ///   u_mid = (u_a + u_b) / 2): the T3's stiffness, and CalculiX's three in-plane mass points
  ///   then integrate the T3's consistent mass exactly (a CPE3 takes one point: another mass);
  /// - plane stress is written as plane strain with E* = E (1 + 2 nu) / (1 + nu)^2 and
  ///   nu* = nu / (1 + nu), whose in-plane stiffness is plane stress's (CalculiX's plane-stress
  ///   elements are a layer of 3D ones, which is not the 2D plane-stress element).
  bool exact = false;
  /// The section of plane-stress (CPS) elements [m] (not with `exact`): CalculiX expands 2D
  /// elements into a layer of 3D ones, closer to plane stress when thin (docs/calculix.md);
  /// every force is scaled by this over the scene's thickness.
  double plane_stress_thickness = 0.01;
};

/// One (time, value) point of an *AMPLITUDE table.
struct AmplitudePoint {
  double t = 0.0;   ///< [s] step time
  double a = 0.0;
};

/// The piecewise-linear table for a load given as means over consecutive intervals
/// [t_start[r], t_end[r]] (r = 0 .. R-1, each starting where the previous ends): the mean of
/// each interval at its midpoint, the first and last means held to the ends of the record, and
/// points equal to both neighbours dropped (the same line). Times are shifted by -origin. With
/// intervals of one length its integral is sum_r mean[r] (t_end[r] - t_start[r]) exactly, and
/// so is the trapezoidal rule over increments of that length (the load CalculiX's average
/// acceleration step applies), as in impactwall's SS22 step, which takes the mean directly.
std::vector<AmplitudePoint> interval_mean_table(const std::vector<double>& t_start,
                                                const std::vector<double>& t_end,
                                                const std::vector<double>& mean, double origin);

/// The integral of a piecewise-linear table, held constant beyond its ends, over [a, b].
double table_integral(const std::vector<AmplitudePoint>& table, double a, double b);

struct CalculixDeck {
  std::string text;                  ///< wall.inp
  std::string element_type;          ///< CPE3, CPS3, CPE6 or CPS6
  int nodes = 0, elements = 0;
  double thickness = 0.0;            ///< section written [m]
  double force_scale = 1.0;          ///< section / the scene's thickness, on every force
  double dt = 0.0;                   ///< the increment [s] (the run's FE step)
  long increments = 0;               ///< of the transient step (0 with static_step)
  double origin = 0.0;               ///< run time of the step's start [s]
  double duration = 0.0;             ///< of the transient step [s]
  int amplitudes = 0;                ///< *AMPLITUDE tables written
  long amplitude_points = 0;
  int loaded_nodes = 0;              ///< nodes with a nonzero interface load
  /// Impulse of the tables of the nodes and directions the interface load reaches, x and y
  /// [N s] (after force_scale): the recorded impulse over [origin, origin + duration] (plus
  /// that of any scene load at the same DOFs).
  double impulse_x = 0.0, impulse_y = 0.0;
  std::vector<int> printed_elements, printed_nodes;   ///< 0-based
  std::vector<std::string> notes;    ///< what the deck does and how it differs (also in it)
};

/// The deck for `scene` on `results` (its mesh and /interface_loads). A coupled run needs its
/// interface load; an FE-only transient run gets its scene loads over its FE steps. Throws
/// InputError when the run has no FE mesh, a coupled run has no interface load (unless
/// static_step), the interface load is zero throughout, or a print request is outside the
/// mesh.
CalculixDeck calculix_deck(const Scene& scene, const StoredResults& results,
                           const CalculixOptions& options);

/// The command: reads RUN_DIR/results.h5 and RUN_DIR/summary.json (the scene's --set
/// overrides), writes OUT_DIR/wall.inp (OUT_DIR created). Throws InputError (exit 2) for a
/// missing or foreign run folder, a format other than kExportFormats, and as calculix_deck.
CalculixDeck export_run(const std::string& run_dir, const std::string& format,
                        const std::string& out_dir, const CalculixOptions& options);

}  // namespace iw

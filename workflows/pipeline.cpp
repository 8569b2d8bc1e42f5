// Run pipeline (see pipeline.h).
#include "workflows/pipeline.h"

#include "core/error.h"
#include "core/io/results_writer.h"
#include "core/io/scene_loader.h"
#include "core/results/summary.h"
#include "core/sim/accuracy.h"
#include "meshing/packing.h"
#include "meshing/wall_mesher.h"

#include <cmath>
#include <filesystem>
#include <memory>

namespace iw {

std::string scene_folder(const Scene& scene) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path folder = fs::path(scene.source_path).parent_path();
  const fs::path abs = folder.empty() ? fs::current_path(ec) : fs::absolute(folder, ec);
  return ec ? folder.string() : abs.lexically_normal().string();
}

FeMesh mesh_scene_body(const Scene& scene) {
  const BodySpec& body = single_fe_body(scene);
  const std::string base_dir =
      std::filesystem::path(scene.source_path).parent_path().string();
  return mesh_body(body.geometry, body.order, base_dir.empty() ? "." : base_dir);
}

std::vector<DiscSpec> scene_discs(const Scene& scene) {
  std::vector<DiscSpec> discs = scene.dem.discs;
  for (std::size_t k = 0; k < scene.dem.sources.size(); ++k) {
    const RockSourceSpec& src = scene.dem.sources[k];
    PackingSpec spec;
    spec.polygon = src.polygon;
    spec.count = src.count;
    spec.target_fraction = src.target_fraction;
    spec.radius.r_min = src.r_min;
    spec.radius.r_max = src.r_max;
    spec.radius.table_radius = src.grading_radius;
    spec.radius.table_passing = src.grading_passing;
    spec.seed = src.seed;
    PackingResult packed;
    try {
      packed = pack_discs(spec);
    } catch (const InputError& e) {
      throw InputError(scene.source_path + ": dem.sources[" + std::to_string(k) + "]: " +
                       e.what());
    }
    for (Eigen::Index i = 0; i < packed.radii.size(); ++i) {
      DiscSpec d;
      d.position = packed.centres.row(i).transpose();
      d.radius = packed.radii(i);
      d.velocity = src.velocity;
      d.material = src.material;
      discs.push_back(d);
    }
  }
  return discs;
}

namespace {

const char* kind_of(const Scene& scene) {
  return scene.coupling.enabled ? "coupled" : scene.dem.enabled ? "dem" : "fe";
}

std::unique_ptr<ResultsWriter> open_writer(const Scene& scene, const RunOptions& options,
                                           const FeMesh& mesh, RunOutcome& out,
                                           const ResumePoint* resume) {
  namespace fs = std::filesystem;
  if (options.out_dir.empty()) return nullptr;
  out.results_path = (fs::path(options.out_dir) / "results.h5").string();
  if (resume) {
    if (!resume->has_results) return nullptr;
    return std::make_unique<ResultsWriter>(out.results_path, resume->position, scene.sha256);
  }
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) throw InputError(options.out_dir + ": cannot create the output folder: " + ec.message());
  // A checkpoint of an earlier run in this folder no longer fits the results written now.
  fs::remove(fs::path(options.out_dir) / kCheckpointFile, ec);
  ResultsMeta meta;
  meta.program_version = program_version();
  meta.scene_text = scene.source_text;
  meta.scene_sha256 = scene.sha256;
  meta.scene_path = scene.source_path;
  meta.scene_dir = scene_folder(scene);
  if (!scene.bodies.empty()) {
    meta.plane = scene.bodies.front().plane == PlaneModel::stress ? "stress" : "strain";
    meta.thickness = scene.bodies.front().thickness;
  } else {
    meta.plane = "none";
    meta.thickness = scene.dem.thickness;
  }
  return std::make_unique<ResultsWriter>(out.results_path, meta, mesh);
}

/// Closes the results file and writes summary.json from what the run produced; then the
/// checkpoint of a stopped run, or removes the one a resumed run started from.
void finish(const Scene& scene, const RunOptions& options, ResultsWriter* writer,
            RunOutcome& out, const ResumePoint* resume, const std::string& state,
            double time_reached) {
  namespace fs = std::filesystem;
  if (options.out_dir.empty()) return;
  if (writer) {
    writer->close();
    out.summary_path = (fs::path(options.out_dir) / "summary.json").string();
    SummaryInputs in;
    in.scene = &scene;
    if (out.mesh.n_nodes() > 0) {
      in.mesh = &out.mesh;
      in.result = &out.result;
    }
    if (out.dem) in.dem = &*out.dem;
    if (out.coupled) in.coupled = &*out.coupled;
    in.results_file = "results.h5";
    if (resume) in.resumed_from = resume->header.time;
    write_summary(out.summary_path, in);
  }
  const std::string checkpoint = (fs::path(options.out_dir) / kCheckpointFile).string();
  if (out.cancelled && options.checkpoint && !state.empty()) {
    CheckpointHeader h;
    h.build = checkpoint_build_id();
    h.scene_sha256 = scene.sha256;
    h.scene_path = scene.source_path;
    h.scene_dir = scene_folder(scene);
    h.scene_text = scene.source_text;
    h.overrides = scene.overrides;
    h.kind = kind_of(scene);
    h.time = time_reached;
    write_checkpoint(checkpoint, h, state);
    out.checkpoint_path = checkpoint;
  } else if (!out.cancelled && resume) {
    std::error_code ec;
    fs::remove(checkpoint, ec);
  }
}

}  // namespace

ResumePoint resume_point(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir + ": no such folder (give the -o folder of the stopped run)");
  ResumePoint p;
  p.dir = dir;
  p.checkpoint_path = (fs::path(dir) / kCheckpointFile).string();
  auto [header, state] = read_checkpoint(p.checkpoint_path);
  p.header = std::move(header);
  p.state = std::make_unique<CheckpointReader>(std::move(state));
  if (p.header.build != checkpoint_build_id())
    throw InputError(p.checkpoint_path + ": written by another build (" + p.header.build +
                     "; this is " + checkpoint_build_id() + "): a resumed run is bitwise the "
                     "uninterrupted one only in the same build; run the scene again");
  // Relative paths in the scene (a .msh file) are resolved against the scene's folder as it was
  // when the run stopped, so a resume from another working folder finds them.
  const std::string base = !p.header.scene_dir.empty()
                               ? p.header.scene_dir
                               : fs::path(p.header.scene_path).parent_path().string();
  p.scene = load_scene_text(p.header.scene_text, p.header.scene_path, p.header.overrides,
                            base.empty() ? "." : base);
  if (p.scene.sha256 != p.header.scene_sha256)
    throw InputError(p.checkpoint_path + ": its scene text and overrides do not hash to its "
                     "scene.sha256 (the file was altered)");
  if (p.header.kind != kind_of(p.scene))
    throw InputError(p.checkpoint_path + ": a '" + p.header.kind + "' checkpoint, but its scene "
                     "is a '" + kind_of(p.scene) + "' run");
  p.has_results = get_position(*p.state, p.position);
  // The summary of the stopped run must be of the same scene (a checkpoint copied in from
  // another run's folder is refused here or by the results file's own hash).
  return p;
}

RunOutcome run_scene(const Scene& scene, const RunOptions& options, ResumePoint* resume) {
  RunOutcome out;
  if (resume && resume->scene.sha256 != scene.sha256)
    throw InputError(resume->checkpoint_path + ": the checkpoint is of another scene");
  CheckpointReader* from = resume ? resume->state.get() : nullptr;
  std::string state;
  if (scene.coupling.enabled) {
    out.mesh = mesh_scene_body(scene);
    const std::vector<DiscSpec> discs = scene_discs(scene);
    const Scene resolved = resolve_accuracy(scene, out.mesh, discs);   // DT of a preset
    CoupledAnalysis analysis(resolved, out.mesh, discs);
    analysis.set_cancel_flag(options.cancel);
    if (options.checkpoint) analysis.set_checkpoint_sink(&state);
    std::unique_ptr<ResultsWriter> writer = open_writer(resolved, options, out.mesh, out, resume);
    out.coupled = analysis.run(writer.get(), options.progress, from);
    out.result = out.coupled->fe;
    out.dem = out.coupled->dem;
    out.cancelled = out.coupled->cancelled;
    finish(resolved, options, writer.get(), out, resume, state, out.coupled->time_reached);
    return out;
  }
  if (scene.dem.enabled) {
    DemAnalysis analysis(scene, scene_discs(scene));
    analysis.set_cancel_flag(options.cancel);
    if (options.checkpoint) analysis.set_checkpoint_sink(&state);
    std::unique_ptr<ResultsWriter> writer = open_writer(scene, options, out.mesh, out, resume);
    out.dem = analysis.run(writer.get(), options.progress, from);
    out.cancelled = out.dem->cancelled;
    finish(scene, options, writer.get(), out, resume, state, out.dem->time_reached);
    return out;
  }
  out.mesh = mesh_scene_body(scene);
  FeAnalysis analysis(scene, out.mesh);
  analysis.set_cancel_flag(options.cancel);
  if (options.checkpoint) analysis.set_checkpoint_sink(&state);
  std::unique_ptr<ResultsWriter> writer = open_writer(scene, options, out.mesh, out, resume);
  out.result = analysis.run(writer.get(), options.progress, from);
  out.cancelled = out.result.cancelled;
  // Unstructured element counts move in steps (a thin body gains a whole row at once), so a
  // small target may be missed; say so instead of passing the nearest count off as the target.
  const GeometrySpec& geometry = scene.bodies.front().geometry;
  if (geometry.element_count > 0) {
    const double ratio = static_cast<double>(out.mesh.n_elements()) / geometry.element_count;
    if (std::abs(ratio - 1.0) > 0.10)
      out.result.warnings.push_back(
          "bodies[0].geometry.element_count = " + std::to_string(geometry.element_count) +
          ": the nearest mesh Gmsh produced has " + std::to_string(out.mesh.n_elements()) +
          " elements (" + std::to_string(static_cast<int>(std::lround(100.0 * (ratio - 1.0)))) +
          " %); give element_size for exact control");
  }
  finish(scene, options, writer.get(), out, resume, state, out.result.time_reached);
  return out;
}

}  // namespace iw

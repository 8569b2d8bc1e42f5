// Run pipeline (see pipeline.h).
#include "app/pipeline.h"

#include "core/error.h"
#include "core/io/results_writer.h"
#include "core/io/summary.h"
#include "core/sim/accuracy.h"
#include "meshing/packing.h"
#include "meshing/wall_mesher.h"

#include <cmath>
#include <filesystem>
#include <memory>

namespace iw {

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

std::unique_ptr<ResultsWriter> open_writer(const Scene& scene, const RunOptions& options,
                                           const FeMesh& mesh, RunOutcome& out) {
  namespace fs = std::filesystem;
  if (options.out_dir.empty()) return nullptr;
  std::error_code ec;
  fs::create_directories(options.out_dir, ec);
  if (ec) throw InputError(options.out_dir + ": cannot create the output folder: " + ec.message());
  out.results_path = (fs::path(options.out_dir) / "results.h5").string();
  ResultsMeta meta;
  meta.program_version = program_version();
  meta.scene_text = scene.source_text;
  meta.scene_sha256 = scene.sha256;
  meta.scene_path = scene.source_path;
  if (!scene.bodies.empty()) {
    meta.plane = scene.bodies.front().plane == PlaneModel::stress ? "stress" : "strain";
    meta.thickness = scene.bodies.front().thickness;
  } else {
    meta.plane = "none";
    meta.thickness = scene.dem.thickness;
  }
  return std::make_unique<ResultsWriter>(out.results_path, meta, mesh);
}

/// Closes the results file and writes summary.json from what the run produced.
void finish(const Scene& scene, const RunOptions& options, ResultsWriter* writer,
            RunOutcome& out) {
  if (!writer) return;
  writer->close();
  out.summary_path = (std::filesystem::path(options.out_dir) / "summary.json").string();
  SummaryInputs in;
  in.scene = &scene;
  if (out.mesh.n_nodes() > 0) {
    in.mesh = &out.mesh;
    in.result = &out.result;
  }
  if (out.dem) in.dem = &*out.dem;
  if (out.coupled) in.coupled = &*out.coupled;
  in.results_file = "results.h5";
  write_summary(out.summary_path, in);
}

}  // namespace

RunOutcome run_scene(const Scene& scene, const RunOptions& options) {
  RunOutcome out;
  if (scene.coupling.enabled) {
    out.mesh = mesh_scene_body(scene);
    const std::vector<DiscSpec> discs = scene_discs(scene);
    const Scene resolved = resolve_accuracy(scene, out.mesh, discs);   // DT of a preset
    CoupledAnalysis analysis(resolved, out.mesh, discs);
    analysis.set_cancel_flag(options.cancel);
    std::unique_ptr<ResultsWriter> writer = open_writer(resolved, options, out.mesh, out);
    out.coupled = analysis.run(writer.get(), options.progress);
    out.result = out.coupled->fe;
    out.dem = out.coupled->dem;
    out.cancelled = out.coupled->cancelled;
    finish(resolved, options, writer.get(), out);
    return out;
  }
  if (scene.dem.enabled) {
    DemAnalysis analysis(scene, scene_discs(scene));
    analysis.set_cancel_flag(options.cancel);
    std::unique_ptr<ResultsWriter> writer = open_writer(scene, options, out.mesh, out);
    out.dem = analysis.run(writer.get(), options.progress);
    out.cancelled = out.dem->cancelled;
    finish(scene, options, writer.get(), out);
    return out;
  }
  out.mesh = mesh_scene_body(scene);
  FeAnalysis analysis(scene, out.mesh);
  analysis.set_cancel_flag(options.cancel);
  std::unique_ptr<ResultsWriter> writer = open_writer(scene, options, out.mesh, out);
  out.result = analysis.run(writer.get(), options.progress);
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
  finish(scene, options, writer.get(), out);
  return out;
}

}  // namespace iw

// Run pipeline (see pipeline.h).
#include "app/pipeline.h"

#include "core/error.h"
#include "core/io/results_writer.h"
#include "core/io/summary.h"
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

RunOutcome run_scene(const Scene& scene, const RunOptions& options) {
  RunOutcome out;
  out.mesh = mesh_scene_body(scene);
  FeAnalysis analysis(scene, out.mesh);
  std::unique_ptr<ResultsWriter> writer;
  namespace fs = std::filesystem;
  if (!options.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(options.out_dir, ec);
    if (ec) throw InputError(options.out_dir + ": cannot create the output folder: " + ec.message());
    out.results_path = (fs::path(options.out_dir) / "results.h5").string();
    ResultsMeta meta;
    meta.program_version = program_version();
    meta.scene_text = scene.source_text;
    meta.scene_sha256 = scene.sha256;
    meta.scene_path = scene.source_path;
    meta.plane = scene.bodies.front().plane == PlaneModel::stress ? "stress" : "strain";
    meta.thickness = scene.bodies.front().thickness;
    writer = std::make_unique<ResultsWriter>(out.results_path, meta, out.mesh);
  }
  out.result = analysis.run(writer.get(), options.progress);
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
  if (writer) {
    writer->close();
    out.summary_path = (fs::path(options.out_dir) / "summary.json").string();
    write_summary(out.summary_path, {&scene, &out.mesh, &out.result, "results.h5"});
  }
  return out;
}

}  // namespace iw

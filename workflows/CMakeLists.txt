# iw_workflows: what the design tool does with the engine, shared by the CLI, the wizard, the
# tests and the benchmarks: the run pipeline (pipeline), the design checks and their
# sensitivity (design, check_explanation, sensitivity), the accuracy study (study), the
# Monte Carlo ensemble (ensemble), the validation suite (validation, validation_dem) and the
# CalculiX export (export_calculix). It sits above core, meshing and standards and below
# reports and the front ends (docs/design.md, "Layers").
add_library(iw_workflows STATIC
  pipeline.cpp
  study.cpp
  validation.cpp
  validation_dem.cpp
  design.cpp
  check_explanation.cpp
  ensemble.cpp
  sensitivity.cpp
  export_calculix.cpp
)
target_link_libraries(iw_workflows PUBLIC iw_core iw_meshing iw_standards
  PRIVATE nlohmann_json::nlohmann_json)
iw_warnings(iw_workflows)

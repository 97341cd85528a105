# The meshing job of the front ends (command line, Python): options, checks, reports (JSON).
tetpress_stage(job SOURCES mesh_job.cpp model_json.cpp lost_parts.cpp
  DEPS tetpress_pipeline tetpress_model tetpress_distance tetpress_io nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)

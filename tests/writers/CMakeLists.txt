# Tests of the writers stage: quality measures, boundary faces, every format read back with
# meshio, gmsh and ../shared/tools/tetquality (python modules missing = failure, not skip).
tetpress_test(writers
  SOURCES test_quality.cpp test_boundary.cpp test_writers.cpp
  DEPS tetpress_writers nlohmann_json::nlohmann_json)

# Per-region quality figures and per-interface fidelity on hand-made labelled cubes.
tetpress_test(interface_fidelity SOURCES test_interface_fidelity.cpp DEPS tetpress_pipeline tetpress_writers)

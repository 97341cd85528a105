# Single-surface readers (OBJ, OFF, STL, PLY) and the shared text cursor.
tetpress_stage(io_surface
  SOURCES text_reader.cpp read_obj.cpp read_off.cpp read_stl.cpp read_ply.cpp read_surface.cpp
  DEPS tetpress_core)
# Multi-region inputs (MSH 4.1, patch manifest, nested closed surfaces) and the input rule.
tetpress_stage(io
  SOURCES canonical_model.cpp read_msh.cpp read_manifest.cpp combine_surfaces.cpp read_boundary_model.cpp
  DEPS tetpress_io_surface nlohmann_json::nlohmann_json)

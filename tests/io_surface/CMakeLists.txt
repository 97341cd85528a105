# Tests of the single-surface readers (OBJ, OFF, STL, PLY): unit, shared models, round trips, fuzz.
tetpress_test(io_surface
  SOURCES test_formats.cpp test_models.cpp test_fuzz.cpp
  DEPS tetpress_io_surface)

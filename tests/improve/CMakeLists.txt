# Measuring tool (not registered with ctest): improve_tune MODEL LEVEL [cache_dir] [key=value ...].
add_executable(improve_tune improve_tune.cpp)
target_link_libraries(improve_tune PRIVATE tetpress_improve tetpress_pipeline tetpress_io tetpress_model
                                           tetpress_distance tetpress_writers fmt::fmt tetpress_flags)
# Unit tests of each part, and improve_mesh end to end (a compressed real model included).
tetpress_test(improve SOURCES test_tet_quality.cpp test_topology.cpp test_flips.cpp test_smoothing.cpp test_insertion.cpp test_contraction.cpp test_diamond_flips.cpp test_improve.cpp
  DEPS tetpress_improve tetpress_pipeline tetpress_io tetpress_model tetpress_distance tetpress_writers TBB::tbb)

# Tests of the finishing stage: hand cases, jittered Kuhn grids, and a compressed real model.
tetpress_test(finish SOURCES test_finish.cpp
  DEPS tetpress_finish tetpress_pipeline tetpress_io tetpress_model tetpress_distance tetpress_writers TBB::tbb)
# Measuring tool (not registered with ctest): finish_tune MODEL [edge_fraction] [cache_dir] [key=value ...].
add_executable(finish_tune finish_tune.cpp)
target_link_libraries(finish_tune PRIVATE tetpress_finish tetpress_pipeline tetpress_io tetpress_model
                                          tetpress_distance tetpress_writers fmt::fmt tetpress_flags)

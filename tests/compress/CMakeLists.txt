# Tests of the compression stage (BMT grids around analytic shapes as input).
tetpress_test(compress SOURCES test_compress.cpp test_compress_labels.cpp test_compress_kernels.cpp test_compress_topology.cpp DEPS tetpress_compress tetpress_bmt TBB::tbb)
# Tuning / timing tool (not registered with ctest): compress_tune [shape] [max_level] [table|time] [threads].
add_executable(compress_tune compress_tune.cpp)
target_include_directories(compress_tune PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(compress_tune PRIVATE tetpress_compress tetpress_bmt TBB::tbb fmt::fmt tetpress_flags)

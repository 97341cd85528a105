# bench_grid: BMT refinement + extraction throughput and memory (prints a table).
add_executable(bench_grid bench_grid.cpp)
target_include_directories(bench_grid PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_grid PRIVATE tetpress_bmt tetpress_distance tetpress_core tetpress_flags TBB::tbb)
target_compile_definitions(bench_grid PRIVATE TETPRESS_BENCH_DATA_DIR="${TETPRESS_DATA_DIR}")

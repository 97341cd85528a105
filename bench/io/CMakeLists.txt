# bench_io: throughput (bytes/s) of the single-surface readers on a generated ~1M-triangle sphere.
# bench_write: throughput (tets/s) of the tet mesh writers on a generated ~1M-tet box.
if(TARGET benchmark::benchmark)
  add_executable(bench_io bench_io.cpp)
  target_include_directories(bench_io PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(bench_io PRIVATE tetpress_io_surface benchmark::benchmark tetpress_flags)
  add_executable(bench_write bench_write.cpp)
  target_include_directories(bench_write PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # writers/fixtures.hpp
  target_link_libraries(bench_write PRIVATE tetpress_writers benchmark::benchmark tetpress_flags)
endif()

# bench_io: throughput (bytes/s) of the single-surface readers on a generated ~1M-triangle sphere.
if(TARGET benchmark::benchmark)
  add_executable(bench_io bench_io.cpp)
  target_include_directories(bench_io PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(bench_io PRIVATE tetpress_io_surface benchmark::benchmark tetpress_flags)
endif()

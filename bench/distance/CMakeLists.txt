# bench_distance: octree / BVH build and query throughput, against brute force and (when
# found) CGAL's AABB_tree, on the saltdome patch complex and a generated 1M-triangle sphere.
add_executable(bench_distance bench_distance.cpp ${PROJECT_SOURCE_DIR}/tests/distance/test_models.cpp)
target_include_directories(bench_distance PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(bench_distance PRIVATE tetpress_distance benchmark::benchmark
                                             nlohmann_json::nlohmann_json tetpress_flags)
target_compile_definitions(bench_distance PRIVATE TETPRESS_DATA_DIR="${TETPRESS_DATA_DIR}")
if(CGAL_FOUND)
  target_link_libraries(bench_distance PRIVATE CGAL::CGAL)
  target_compile_definitions(bench_distance PRIVATE TETPRESS_HAVE_CGAL=1)
endif()

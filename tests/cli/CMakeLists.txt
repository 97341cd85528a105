# Command-line tests: they run the tetpress program (so they depend on it being built).
tetpress_test(cli SOURCES test_info.cpp test_bad_input.cpp test_mesh_command.cpp test_fuzz_dirty.cpp DEPS nlohmann_json::nlohmann_json
              LABELS regression)
add_dependencies(test_cli tetpress)

# End-to-end meshing of the shared models, judged by ../shared/tools/tetquality. The
# ~1M-tet cases carry the label "slow" (optional: ctest -L slow).
add_executable(test_mesh_models test_mesh_models.cpp)
target_include_directories(test_mesh_models PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_mesh_models PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main tetpress_flags)
target_compile_definitions(test_mesh_models PRIVATE TETPRESS_DATA_DIR="${TETPRESS_DATA_DIR}"
  TETPRESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TETPRESS_BINARY="$<TARGET_FILE:tetpress>" TETPRESS_TETQUALITY="${PROJECT_SOURCE_DIR}/../shared/tools/tetquality")
add_dependencies(test_mesh_models tetpress)
gtest_discover_tests(test_mesh_models TEST_FILTER "-*MeshModelsFine*:*MeshLevelsFine*:*MeshDirtyFine*" PROPERTIES LABELS regression TIMEOUT 600)
gtest_discover_tests(test_mesh_models TEST_FILTER "*MeshModelsFine*:*MeshLevelsFine*:*MeshDirtyFine*" TEST_SUFFIX ".slow" PROPERTIES LABELS slow TIMEOUT 1800)

# The report's per-region quality and per-interface fidelity, judged by tetquality.
tetpress_test(report_regions SOURCES test_report_regions.cpp DEPS nlohmann_json::nlohmann_json LABELS regression)
add_dependencies(test_report_regions tetpress)

# Every multi-region shared model from both input forms, judged by tetquality, Gmsh and
# meshio (the ~1M-tet cases of the two smaller models carry the label "slow").
add_executable(test_mesh_multi test_mesh_multi.cpp)
target_include_directories(test_mesh_multi PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_mesh_multi PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main tetpress_flags)
target_compile_definitions(test_mesh_multi PRIVATE TETPRESS_DATA_DIR="${TETPRESS_DATA_DIR}"
  TETPRESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TETPRESS_BINARY="$<TARGET_FILE:tetpress>"
  TETPRESS_TETQUALITY="${PROJECT_SOURCE_DIR}/../shared/tools/tetquality")
add_dependencies(test_mesh_multi tetpress)
gtest_discover_tests(test_mesh_multi TEST_FILTER "-*MeshMultiFine*:*MeshMultiLevelsFine*" PROPERTIES LABELS regression TIMEOUT 900)
gtest_discover_tests(test_mesh_multi TEST_FILTER "*MeshMultiFine*:*MeshMultiLevelsFine*" TEST_SUFFIX ".slow" PROPERTIES LABELS slow TIMEOUT 1800)

# Sizing (--tolerance, --region-edge), judged by tetquality.
add_executable(test_mesh_sizing test_mesh_sizing.cpp)
target_include_directories(test_mesh_sizing PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_mesh_sizing PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main tetpress_flags)
target_compile_definitions(test_mesh_sizing PRIVATE TETPRESS_DATA_DIR="${TETPRESS_DATA_DIR}"
  TETPRESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TETPRESS_BINARY="$<TARGET_FILE:tetpress>"
  TETPRESS_TETQUALITY="${PROJECT_SOURCE_DIR}/../shared/tools/tetquality")
add_dependencies(test_mesh_sizing tetpress)
gtest_discover_tests(test_mesh_sizing TEST_FILTER "-*Slow" PROPERTIES LABELS regression TIMEOUT 900)
gtest_discover_tests(test_mesh_sizing TEST_FILTER "*Slow" TEST_SUFFIX ".slow" PROPERTIES LABELS slow TIMEOUT 1800)

# Several resolutions in one run, pictures and the progress display.
add_executable(test_mesh_levels test_mesh_levels.cpp)
target_include_directories(test_mesh_levels PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_mesh_levels PRIVATE nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main tetpress_flags)
target_compile_definitions(test_mesh_levels PRIVATE TETPRESS_DATA_DIR="${TETPRESS_DATA_DIR}"
  TETPRESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" TETPRESS_BINARY="$<TARGET_FILE:tetpress>")
add_dependencies(test_mesh_levels tetpress)
gtest_discover_tests(test_mesh_levels PROPERTIES LABELS regression TIMEOUT 600)

# The command's heap settings (apps/tetpress/heap_settings.cpp).
tetpress_test(heap_settings SOURCES test_heap_settings.cpp ${PROJECT_SOURCE_DIR}/apps/tetpress/heap_settings.cpp)
target_include_directories(test_heap_settings PRIVATE ${PROJECT_SOURCE_DIR}/apps/tetpress)

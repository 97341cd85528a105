# Every test program with the "unit" label, for builds that run only those (the sanitizer
# build of .ci/run): cmake --build B --target tetpress_unit_tests.
add_custom_target(tetpress_unit_tests)

# tetpress_test(NAME SOURCES... DEPS...): one GoogleTest runner per stage, registered with ctest.
function(tetpress_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main tetpress_flags)
  target_compile_definitions(test_${name} PRIVATE
    TETPRESS_DATA_DIR="${TETPRESS_DATA_DIR}"
    TETPRESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TETPRESS_BINARY="$<TARGET_FILE:tetpress>"
    TETPRESS_TETQUALITY="${PROJECT_SOURCE_DIR}/../shared/tools/tetquality")
  set(labels unit)
  if(ARG_LABELS)
    set(labels ${ARG_LABELS})
  endif()
  if("unit" IN_LIST labels)
    add_dependencies(tetpress_unit_tests test_${name})
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

add_subdirectory(io_surface)
add_subdirectory(io_model)
add_subdirectory(model)
add_subdirectory(distance)
add_subdirectory(bmt)
add_subdirectory(writers)
add_subdirectory(dmesh)
add_subdirectory(compress)
add_subdirectory(cli)
add_subdirectory(improve)
add_subdirectory(picture)
add_subdirectory(python)

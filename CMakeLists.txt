cmake_minimum_required(VERSION 3.25)
project(tetpress VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TETPRESS_BUILD_TESTS "Build the GoogleTest runners" ON)
option(TETPRESS_BUILD_BENCH "Build the benchmarks (needs Google Benchmark; CGAL optional)" ON)
option(TETPRESS_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(TETPRESS_WERROR "Treat warnings as errors" ON)
option(TETPRESS_BUILD_PYTHON "Build the Python module (pybind11, numpy) into <build>/python" ON)
if(TETPRESS_SANITIZE)
  set(TETPRESS_BUILD_PYTHON OFF)  # an instrumented extension would need the ASan runtime preloaded
endif()
# The stage libraries are linked into the Python extension (a shared object) as well.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(TETPRESS_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "The shared test models (../shared/data)")

find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Warnings and sanitizers for every target of this project (not for dependencies).
add_library(tetpress_flags INTERFACE)
target_compile_options(tetpress_flags INTERFACE -Wall -Wextra -Wshadow -Wpedantic)
if(TETPRESS_WERROR)
  target_compile_options(tetpress_flags INTERFACE -Werror)
endif()
if(TETPRESS_SANITIZE)
  target_compile_options(tetpress_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=all)
  target_link_options(tetpress_flags INTERFACE -fsanitize=address,undefined)
endif()

# tetpress_stage(NAME SOURCES... [DEPS targets...]): one static library per pipeline stage.
function(tetpress_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(tetpress_${name} STATIC ${ARG_SOURCES})
  target_include_directories(tetpress_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                              PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(tetpress_${name} PUBLIC tetpress_flags ${ARG_DEPS})
endfunction()

# tetpress_avx2_source(TARGET FILE): on x86-64, FILE joins TARGET compiled for AVX2 without FMA
# (a fused multiply-add would round differently from the SSE2 kernels), and TARGET gets
# TETPRESS_AVX2_KERNELS; its kernels are chosen at run time (cpu_has_avx2, core/lanes.hpp).
function(tetpress_avx2_source target file)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    target_sources(${target} PRIVATE ${file})
    set_source_files_properties(${file} PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
    target_compile_definitions(${target} PRIVATE TETPRESS_AVX2_KERNELS)
  endif()
endfunction()

add_subdirectory(src)

# The library: every stage in one link target.
add_library(tetpress_lib INTERFACE)
target_link_libraries(tetpress_lib INTERFACE tetpress_core tetpress_io tetpress_model
                                             tetpress_distance tetpress_bmt tetpress_writers
                                             tetpress_dmesh tetpress_compress tetpress_improve tetpress_pipeline
                                             tetpress_job tetpress_picture)

add_subdirectory(apps/tetpress)
install(TARGETS tetpress RUNTIME DESTINATION bin)
if(TETPRESS_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(TETPRESS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(TETPRESS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Improvement stage: flips, constrained smoothing and halted-vertex placement on a worklist.
tetpress_stage(improve SOURCES tet_quality.cpp diamond_flips.cpp tet_topology.cpp flips.cpp smoothing.cpp insertion.cpp contraction.cpp schedule.cpp improve.cpp
  DEPS tetpress_core TBB::tbb fmt::fmt)
# x86-64: the tet-quality kernel also in four AVX2 lanes, chosen at run time (same bits); only
# that file is compiled for AVX2, without FMA.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(tetpress_improve PRIVATE quality_avx2.cpp)
  set_source_files_properties(quality_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
  target_compile_definitions(tetpress_improve PRIVATE TETPRESS_AVX2_KERNELS)
endif()

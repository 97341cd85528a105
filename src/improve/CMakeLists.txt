# Improvement stage: flips, constrained smoothing and halted-vertex placement on a worklist.
tetpress_stage(improve SOURCES tet_quality.cpp diamond_flips.cpp tet_topology.cpp flips.cpp smoothing.cpp insertion.cpp contraction.cpp schedule.cpp improve.cpp
  DEPS tetpress_core TBB::tbb fmt::fmt)
# The tet-quality kernel also in four AVX2 lanes (same bits).
tetpress_avx2_source(tetpress_improve quality_avx2.cpp)

# Mass-spring compression of the d-mesh onto the boundary.
tetpress_stage(compress SOURCES altitude_kernel.cpp compress.cpp springs.cpp topology.cpp DEPS tetpress_core TBB::tbb fmt::fmt)
# errno is never read: lets sqrt vectorize (results unchanged).
target_compile_options(tetpress_compress PRIVATE -fno-math-errno)
# x86-64: the tet kernels also in four AVX2 lanes, chosen at run time (same bits). Only that
# file is compiled for AVX2, without FMA (a fused multiply-add would round differently).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(tetpress_compress PRIVATE kernels_avx2.cpp)
  set_source_files_properties(kernels_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma")
  target_compile_definitions(tetpress_compress PRIVATE TETPRESS_AVX2_KERNELS)
endif()

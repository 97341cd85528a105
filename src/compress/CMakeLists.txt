# Mass-spring compression of the d-mesh onto the boundary.
tetpress_stage(compress SOURCES altitude_kernel.cpp compress.cpp springs.cpp topology.cpp DEPS tetpress_core TBB::tbb fmt::fmt)
# errno is never read: lets sqrt vectorize (results unchanged).
target_compile_options(tetpress_compress PRIVATE -fno-math-errno)
# The kernels also in four AVX2 lanes (same bits).
tetpress_avx2_source(tetpress_compress kernels_avx2.cpp)

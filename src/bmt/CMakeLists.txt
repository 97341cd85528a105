# The adaptive binary-bisection tetrahedral grid (BMT).
tetpress_stage(bmt SOURCES placeholder.cpp DEPS tetpress_core TBB::tbb)

# The adaptive binary-bisection tetrahedral grid (BMT).
tetpress_stage(bmt SOURCES grid.cpp build.cpp extract.cpp DEPS tetpress_core TBB::tbb)

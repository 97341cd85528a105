# Mass-spring compression of the d-mesh onto the boundary.
tetpress_stage(compress SOURCES placeholder.cpp DEPS tetpress_core TBB::tbb)

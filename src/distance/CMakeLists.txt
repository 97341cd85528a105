# Exact point-to-boundary distances (octree), sides, winding numbers, self-intersections.
tetpress_stage(distance SOURCES placeholder.cpp DEPS tetpress_core TBB::tbb)

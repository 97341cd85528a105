# Exact point-to-boundary distances (octree), sides, winding numbers, self-intersections, sizing.
tetpress_stage(distance
  SOURCES point_triangle.cpp bvh.cpp boundary_distance.cpp winding_numbers.cpp
          self_intersections.cpp feature_size.cpp junction_curves.cpp winding_solid.cpp
          sizing.cpp
  DEPS tetpress_core TBB::tbb)

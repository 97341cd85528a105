# Tests of the d-mesh stage (BMT grids as realistic input, tiny hand-made and Kuhn grids).
tetpress_test(dmesh SOURCES test_dmesh.cpp test_dmesh_grids.cpp test_dmesh_diamonds.cpp test_dmesh_landing.cpp
              test_dmesh_settle.cpp test_label_regions.cpp test_dmesh_bisect.cpp DEPS tetpress_dmesh tetpress_bmt tetpress_distance TBB::tbb)

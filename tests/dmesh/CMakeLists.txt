# Tests of the d-mesh stage (BMT grids as realistic input).
tetpress_test(dmesh SOURCES test_dmesh.cpp test_dmesh_grids.cpp test_label_regions.cpp DEPS tetpress_dmesh tetpress_bmt tetpress_distance TBB::tbb)

# Tests of the BMT grid stage.
tetpress_test(bmt SOURCES test_bmt.cpp DEPS tetpress_bmt tetpress_distance TBB::tbb)

# tests of this stage: tetpress_test(...)
tetpress_test(distance SOURCES test_distance.cpp test_models_regression.cpp test_models.cpp
                      test_feature_size.cpp test_bvh.cpp test_winding_solid.cpp test_sizing.cpp
                      test_exact_orient.cpp
              DEPS tetpress_distance nlohmann_json::nlohmann_json TBB::tbb)
tetpress_test(junction_curves SOURCES test_junction_curves.cpp DEPS tetpress_distance tetpress_io)

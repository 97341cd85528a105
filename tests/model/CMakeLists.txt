tetpress_test(model SOURCES test_model_check.cpp DEPS tetpress_model)

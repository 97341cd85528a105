# Validation and facts of a boundary model.
tetpress_stage(model SOURCES model_check.cpp DEPS tetpress_core)

# Validation and facts of a boundary model.
tetpress_stage(model SOURCES validate.cpp model_facts.cpp DEPS tetpress_core)

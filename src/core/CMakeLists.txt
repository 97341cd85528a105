tetpress_stage(core SOURCES boundary_model.cpp DEPS spdlog::spdlog fmt::fmt)

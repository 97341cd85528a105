tetpress_stage(core SOURCES boundary_model.cpp face_pairs.cpp DEPS spdlog::spdlog fmt::fmt TBB::tbb)

add_executable(tetpress main.cpp heap_settings.cpp info_command.cpp mesh_command.cpp progress_display.cpp)
target_link_libraries(tetpress PRIVATE tetpress_lib CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog TBB::tbb)

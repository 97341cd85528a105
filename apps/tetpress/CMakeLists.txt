add_executable(tetpress main.cpp info_command.cpp mesh_command.cpp model_json.cpp)
target_link_libraries(tetpress PRIVATE tetpress_lib CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog TBB::tbb)

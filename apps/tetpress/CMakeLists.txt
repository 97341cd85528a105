add_executable(tetpress main.cpp)
target_link_libraries(tetpress PRIVATE tetpress_lib CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)

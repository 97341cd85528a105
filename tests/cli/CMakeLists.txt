# Command-line tests: they run the tetpress program (so they depend on it being built).
tetpress_test(cli SOURCES test_info.cpp test_bad_input.cpp test_mesh_command.cpp DEPS nlohmann_json::nlohmann_json LABELS regression)
add_dependencies(test_cli tetpress)

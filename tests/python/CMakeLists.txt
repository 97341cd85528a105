# The Python module's tests (pytest, Debian python3-pytest), one ctest entry; label regression
# (they mesh real models; not in the sanitizer build, which builds no Python module).
if(TETPRESS_BUILD_PYTHON)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME PythonModule.Pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(PythonModule.Pytest PROPERTIES
    LABELS regression
    TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TETPRESS_BINARY=$<TARGET_FILE:tetpress>;TETPRESS_SOURCE_DIR=${PROJECT_SOURCE_DIR};TETPRESS_DATA_DIR=${TETPRESS_DATA_DIR}")
endif()

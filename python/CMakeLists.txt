# The Python module: the package python/tetpress/ and its extension _tetpress (pybind11),
# put together in <build>/python/tetpress/ (PYTHONPATH=<build>/python) and installed.
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(TETPRESS_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/tetpress)
pybind11_add_module(_tetpress MODULE NO_EXTRAS tetpress_module.cpp)  # NO_EXTRAS: no LTO (the link stays short)
target_link_libraries(_tetpress PRIVATE tetpress_lib tetpress_flags TBB::tbb spdlog::spdlog fmt::fmt)
set_target_properties(_tetpress PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TETPRESS_PYTHON_DIR})
configure_file(tetpress/__init__.py ${TETPRESS_PYTHON_DIR}/__init__.py COPYONLY)

# cmake --install: where the interpreter looks for packages, relative to its scheme's base
# (Debian: lib/python3.X/dist-packages, found under the default prefix /usr/local).
execute_process(COMMAND ${Python_EXECUTABLE} -c
                  "import os, sysconfig; p = sysconfig.get_paths(); print(os.path.relpath(p['platlib'], p['data']))"
                OUTPUT_VARIABLE TETPRESS_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
install(TARGETS _tetpress LIBRARY DESTINATION ${TETPRESS_PYTHON_INSTALL_DIR}/tetpress)
install(FILES tetpress/__init__.py DESTINATION ${TETPRESS_PYTHON_INSTALL_DIR}/tetpress)

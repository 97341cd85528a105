# The Python module: the package python/tetpress/ and its extension _tetpress (pybind11),
# put together in <build>/python/tetpress/ (PYTHONPATH=<build>/python) and installed.
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(TETPRESS_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/tetpress)
pybind11_add_module(_tetpress MODULE tetpress_module.cpp)
target_link_libraries(_tetpress PRIVATE tetpress_lib tetpress_flags TBB::tbb spdlog::spdlog fmt::fmt)
set_target_properties(_tetpress PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TETPRESS_PYTHON_DIR})
configure_file(tetpress/__init__.py ${TETPRESS_PYTHON_DIR}/__init__.py COPYONLY)

# cmake --install: into the interpreter's site-packages under the install prefix.
execute_process(COMMAND ${Python_EXECUTABLE} -c
                  "import sysconfig; print(sysconfig.get_path('platlib', vars={'platbase': '', 'base': ''}).lstrip('/'))"
                OUTPUT_VARIABLE TETPRESS_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
install(TARGETS _tetpress LIBRARY DESTINATION ${TETPRESS_PYTHON_INSTALL_DIR}/tetpress)
install(FILES tetpress/__init__.py DESTINATION ${TETPRESS_PYTHON_INSTALL_DIR}/tetpress)

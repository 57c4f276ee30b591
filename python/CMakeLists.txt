# The Python module `geodesc` (pybind11, Debian's pybind11-dev): a thin layer
# over the geodesc library, built into build/python/ where scripts/setup.sh
# points the system python3 (a .pth file) and the tests point PYTHONPATH.
# Debian's python3-numpy / -h5py / -pytest belong to the system interpreter,
# so that is the one built for, even where a pyenv or conda python3 comes
# first on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

file(GLOB GEODESC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# NO_EXTRAS: no link-time optimisation, which costs CI a minute of linking
# for a layer whose time is all spent in the library.
pybind11_add_module(geodesc_python MODULE NO_EXTRAS ${GEODESC_PYTHON_SOURCES})
# The package geodesc/: the compiled module as geodesc._geodesc beside the
# pure-Python parts (python/geodesc/*.py: __init__ re-exports the compiled
# API, distributed runs the sharded pipeline on Dask).
set_target_properties(geodesc_python PROPERTIES OUTPUT_NAME _geodesc
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/geodesc)
file(GLOB GEODESC_PYTHON_PACKAGE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/geodesc/*.py)
add_custom_command(TARGET geodesc_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${GEODESC_PYTHON_PACKAGE} ${CMAKE_BINARY_DIR}/python/geodesc/
  COMMENT "geodesc Python package files")
# No tcmalloc here: a malloc replacement cannot be loaded into a running
# interpreter (LD_PRELOAD it for speed, README "Python").
target_link_libraries(geodesc_python PRIVATE geodesc)
target_compile_options(geodesc_python PRIVATE -Wall)
geodesc_unity(geodesc_python)
# Installed beside the C++ package, under the prefix's Python path.
set(GEODESC_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/geodesc)
install(TARGETS geodesc_python LIBRARY DESTINATION ${GEODESC_PYTHON_INSTALL_DIR} COMPONENT python)
install(FILES ${GEODESC_PYTHON_PACKAGE} DESTINATION ${GEODESC_PYTHON_INSTALL_DIR} COMPONENT python)
# For the pytest entry in tests/CMakeLists.txt.
set(GEODESC_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")

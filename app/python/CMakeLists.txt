# The Python module `import ibvs` (docs/python.md): the bindings (module.cpp,
# one translation unit) and a pure-Python package around them, assembled in
# BUILD/python/ibvs so that PYTHONPATH=BUILD/python imports it from the build tree.
# On when Debian's pybind11-dev, python3-dev and python3-numpy are there; quietly
# skipped when they are not.
if(DEFINED IBVS_BUILD_PYTHON AND NOT IBVS_BUILD_PYTHON)
  return()
endif()
# Debian's interpreter, not the first python3 on the PATH (a pyenv without numpy, say).
if(EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
set(IBVS_PYTHON_FOUND OFF)
if(Python3_FOUND AND pybind11_FOUND)
  set(IBVS_PYTHON_FOUND ON)
endif()
option(IBVS_BUILD_PYTHON "Build the Python module (Debian's pybind11-dev, python3-dev, python3-numpy)" ${IBVS_PYTHON_FOUND})
if(NOT IBVS_BUILD_PYTHON)
  return()
endif()
if(NOT IBVS_PYTHON_FOUND)
  message(FATAL_ERROR "IBVS_BUILD_PYTHON=ON but pybind11 or Python 3 (Development, NumPy) was not found "
                      "(apt install pybind11-dev python3-dev python3-numpy, or -DIBVS_BUILD_PYTHON=OFF)")
endif()

set(IBVS_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "PYTHONPATH of the module in the build tree")
# NO_EXTRAS: no LTO pass (link time on a 2-core CI machine); the library it wraps is optimized already.
pybind11_add_module(_ibvs MODULE NO_EXTRAS module.cpp ${PROJECT_BINARY_DIR}/app/version.cpp)
# Glue, not a hot path (the trials run in the library): -O1 compiles it in three quarters of -O3's time.
set_source_files_properties(module.cpp PROPERTIES COMPILE_OPTIONS -O1)
target_include_directories(_ibvs PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(_ibvs PRIVATE ibvs_lib ibvs_options)
# Only PyInit__ibvs is exported, not the static library's symbols.
target_link_options(_ibvs PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(_ibvs PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IBVS_PYTHON_DIR}/ibvs)
# The pure-Python part, copied beside the extension whenever it changes.
add_custom_command(OUTPUT ${IBVS_PYTHON_DIR}/ibvs/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/ibvs/__init__.py
                           ${IBVS_PYTHON_DIR}/ibvs/__init__.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ibvs/__init__.py)
target_sources(_ibvs PRIVATE ${IBVS_PYTHON_DIR}/ibvs/__init__.py)

# Where Debian's python3 looks for packages under the prefix (/usr and /usr/local both have
# lib/python3.X/dist-packages on its sys.path).
set(IBVS_PYTHON_INSTALL_DIR "lib/python3.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Install folder of the Python package, relative to the prefix")
install(TARGETS _ibvs LIBRARY DESTINATION ${IBVS_PYTHON_INSTALL_DIR}/ibvs)
install(FILES ibvs/__init__.py DESTINATION ${IBVS_PYTHON_INSTALL_DIR}/ibvs)

# The version `ibvs --version`, run.json and summary.json report: the project's
# version and the commit it was built from (git describe at configure time;
# the project version alone when git or the repository is missing, e.g. a
# source tarball). Only app/version.cpp depends on it, so a new commit
# recompiles one file.
set(IBVS_VERSION_STRING "${PROJECT_VERSION}")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --exclude=*
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE IBVS_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE IBVS_GIT_RESULT ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE IBVS_GIT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE IBVS_GIT_DIR_RESULT ERROR_QUIET)
  if(IBVS_GIT_RESULT EQUAL 0 AND IBVS_GIT_DESCRIBE MATCHES "^[0-9a-f]+(-dirty)?$")
    set(IBVS_VERSION_STRING "${PROJECT_VERSION}+g${IBVS_GIT_DESCRIBE}")
  endif()
  # Configure again when HEAD moves (a commit, a checkout), so the hash follows.
  if(IBVS_GIT_DIR_RESULT EQUAL 0)
    foreach(f HEAD index)
      if(EXISTS "${IBVS_GIT_DIR}/${f}")
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${IBVS_GIT_DIR}/${f}")
      endif()
    endforeach()
  endif()
endif()
message(STATUS "ibvs version: ${IBVS_VERSION_STRING}")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

file(GLOB IBVS_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ibvs ${IBVS_APP_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
target_include_directories(ibvs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ibvs PRIVATE ibvs_mpi ibvs_lib CLI11::CLI11 ibvs_options)
set_target_properties(ibvs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# `ibvs plot` finds share/plot/ibvs_plot.py here first (a build tree), then beside the installed binary.
target_compile_definitions(ibvs PRIVATE IBVS_SOURCE_SHARE_DIR="${PROJECT_SOURCE_DIR}/share")
add_subdirectory(python)  # import ibvs (docs/python.md): on when pybind11 and Python 3 are found

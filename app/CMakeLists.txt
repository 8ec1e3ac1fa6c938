file(GLOB IBVS_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ibvs ${IBVS_APP_SOURCES})
target_link_libraries(ibvs PRIVATE ibvs_mpi ibvs_lib CLI11::CLI11 ibvs_options)
set_target_properties(ibvs PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(ibvs PRIVATE IBVS_VERSION="${PROJECT_VERSION}"
  # `ibvs plot` finds share/plot/ibvs_plot.py here first (a build tree), then beside the installed binary.
  IBVS_SOURCE_SHARE_DIR="${PROJECT_SOURCE_DIR}/share")

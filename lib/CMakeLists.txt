# The library holds all the logic; app/ only parses the command line.
file(GLOB_RECURSE IBVS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(IBVS_MPI_ENGINE ${CMAKE_CURRENT_SOURCE_DIR}/src/experiment/engines/mpi_engine.cpp)
list(REMOVE_ITEM IBVS_SOURCES ${IBVS_MPI_ENGINE})
add_library(ibvs_lib STATIC ${IBVS_SOURCES})
target_include_directories(ibvs_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(ibvs_lib SYSTEM PUBLIC ${PCG_INCLUDE_DIR})
target_link_libraries(ibvs_lib PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
                               PkgConfig::NETTLE PRIVATE ibvs_options)
# The CLI's own options (warnings, sanitizers) apply to everything linking the library.
target_link_libraries(ibvs_lib INTERFACE ibvs_options)
set_target_properties(ibvs_lib PROPERTIES OUTPUT_NAME ibvs POSITION_INDEPENDENT_CODE ON)
# The gpf's kernels and the pseudo-inverse's point path are compiled for several
# instruction sets in one unit (ibvs/platform/isa.hpp) and must give the same
# bits on each: no FMA contraction (docs/gpf-kernels.md, docs/performance.md).
# -Wno-psabi: the kernels' 4-wide vector helpers are only inlined into the AVX2 path.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/estimation/gpf_kernels.cpp
                            ${CMAKE_CURRENT_SOURCE_DIR}/src/control/pinv.cpp
                            PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-Wno-psabi")

# The MPI engine beside the other engines, its own target so that only what
# links it needs MPI: with IBVS_WITH_MPI the real engine, else only the check
# that refuses a run started under mpirun.
add_library(ibvs_mpi STATIC ${IBVS_MPI_ENGINE})
target_link_libraries(ibvs_mpi PUBLIC ibvs_lib PRIVATE ibvs_options)
if(IBVS_WITH_MPI)
  # The C bindings only; mpi.h's macros are then read from a system header (no warnings).
  target_link_libraries(ibvs_mpi PRIVATE MPI::MPI_CXX)
  target_compile_definitions(ibvs_mpi PRIVATE IBVS_WITH_MPI=1 OMPI_SKIP_MPICXX=1)
endif()

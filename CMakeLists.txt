cmake_minimum_required(VERSION 3.25)
project(ibvs VERSION 0.1.0 DESCRIPTION "Image-based visual servoing with online depth estimation" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(IBVS_WERROR "Treat warnings as errors (on in CI)" OFF)
option(IBVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IBVS_BUILD_TESTS "Build the Catch2 tests" ON)
option(IBVS_BUILD_BENCH "Build the Google Benchmark programs" OFF)
option(IBVS_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

# Every dependency comes from Debian's packages (see README, "Dependencies").
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_path(PCG_INCLUDE_DIR pcg_random.hpp REQUIRED DOC "Debian package libpcg-cpp-dev")
# SHA-256 of the rows a run certifies (Debian package nettle-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
# MPI backend of mc and sweep (docs/monte-carlo.md, "Beyond one machine"): on when MPI is found.
find_package(MPI COMPONENTS CXX QUIET)
option(IBVS_WITH_MPI "Build the MPI backend of ibvs mc and sweep (Debian's libopenmpi-dev)" ${MPI_CXX_FOUND})
if(IBVS_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "IBVS_WITH_MPI=ON but no MPI was found (apt install libopenmpi-dev, or -DIBVS_WITH_MPI=OFF)")
endif()

add_library(ibvs_options INTERFACE)
target_compile_options(ibvs_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                              -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                              -Wimplicit-fallthrough
                                              -Wno-missing-field-initializers)  # key tables list only what they set
# Math functions need not set errno (nothing reads it after sqrt or log): sqrt
# becomes one instruction instead of a call guarded for negative arguments.
# Values are unchanged (no reassociation, no contraction).
target_compile_options(ibvs_options INTERFACE -fno-math-errno)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string (GCC bug 105329).
target_compile_options(ibvs_options INTERFACE $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(IBVS_WERROR)
  target_compile_options(ibvs_options INTERFACE -Werror)
endif()
if(IBVS_SANITIZE)
  target_compile_options(ibvs_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(ibvs_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(lib)
add_subdirectory(app)

if(IBVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # The MPI tests launch the binary through this mpirun; without it they skip with a warning.
  find_program(IBVS_MPIRUN NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
  if(IBVS_WITH_MPI AND IBVS_MPIRUN)
    target_compile_definitions(ibvs_tests PRIVATE IBVS_MPIRUN="${IBVS_MPIRUN}")
  endif()
endif()
if(IBVS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(IBVS_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(GNUInstallDirs)
install(TARGETS ibvs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The manual page ibvs(1), made by the binary from its own help text.
add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/ibvs.1 COMMAND ibvs man --output ${PROJECT_BINARY_DIR}/ibvs.1
                   DEPENDS ibvs COMMENT "Writing the man page ibvs.1")
add_custom_target(ibvs_man ALL DEPENDS ${PROJECT_BINARY_DIR}/ibvs.1)
install(FILES ${PROJECT_BINARY_DIR}/ibvs.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ibvs/configs)
install(DIRECTORY share/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ibvs USE_SOURCE_PERMISSIONS)
# bash-completion loads completions/<command> on demand.
install(FILES share/completion/ibvs.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME ibvs)

# Each bench/bench_*.cpp becomes its own Google Benchmark program in bin/.
find_package(benchmark REQUIRED)
file(GLOB IBVS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${IBVS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ibvs_lib benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE IBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  # CI's check that every benchmark still builds and runs: each benchmark one
  # iteration (--benchmark_min_time=0), nothing timed. ctest -L bench.smoke
  # runs only these; they exist only when the tests are on (enable_testing).
  add_test(NAME bench.smoke.${name} COMMAND ${name} --benchmark_min_time=0)
  set_tests_properties(bench.smoke.${name} PROPERTIES LABELS bench.smoke ENVIRONMENT "OMP_NUM_THREADS=2")
endforeach()

# ViSP's own loop (bench/visp/), for the comparison the README reports; built
# only when Debian's ViSP libraries are installed (libvisp-vs-dev,
# libvisp-robot-dev: they ship no CMake config of their own without the
# whole libvisp-dev).
find_path(IBVS_VISP_INCLUDE_DIR visp3/vs/vpServo.h PATH_SUFFIXES x86_64-linux-gnu)
find_path(IBVS_OPENCV_INCLUDE_DIR opencv2/calib3d/calib3d.hpp PATH_SUFFIXES opencv4)  # ViSP's headers include it
find_library(IBVS_VISP_VS visp_vs)
find_library(IBVS_VISP_ROBOT visp_robot)
find_library(IBVS_VISP_FEATURES visp_visual_features)
find_library(IBVS_VISP_CORE visp_core)
if(IBVS_VISP_INCLUDE_DIR AND IBVS_OPENCV_INCLUDE_DIR AND IBVS_VISP_VS AND IBVS_VISP_ROBOT AND IBVS_VISP_FEATURES AND IBVS_VISP_CORE)
  add_executable(bench_visp_loop visp/bench_visp_loop.cpp)
  target_include_directories(bench_visp_loop SYSTEM PRIVATE ${IBVS_VISP_INCLUDE_DIR} ${IBVS_OPENCV_INCLUDE_DIR})
  target_link_libraries(bench_visp_loop PRIVATE ${IBVS_VISP_VS} ${IBVS_VISP_ROBOT} ${IBVS_VISP_FEATURES}
                                                ${IBVS_VISP_CORE} benchmark::benchmark)
  # ViSP 3.5's headers are C++17 (C++20 rejects their vpArray2D<T>() constructor names).
  set_target_properties(bench_visp_loop PROPERTIES CXX_STANDARD 17 RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_test(NAME bench.smoke.bench_visp_loop COMMAND bench_visp_loop --benchmark_min_time=0)
  set_tests_properties(bench.smoke.bench_visp_loop PROPERTIES LABELS bench.smoke)
  message(STATUS "ViSP found: bench_visp_loop will be built")
endif()

# Standalone generator of the ViSP reference traces in tests/data/visp/features/.
# NOT part of the ibvs build. Build it out of the source tree, e.g.
#   cmake -S share/visp-reference -B /tmp/visp-reference-build -DCMAKE_BUILD_TYPE=Release
#   cmake --build /tmp/visp-reference-build
# Needs Debian's libvisp-dev (ViSP 3.5.0).
cmake_minimum_required(VERSION 3.16)
project(ibvs_visp_reference CXX)

set(CMAKE_CXX_STANDARD 14)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_robot visp_visual_features visp_vs)

add_executable(visp-feature-traces src/visp_feature_traces.cpp)
target_include_directories(visp-feature-traces PRIVATE ${VISP_INCLUDE_DIRS})
target_link_libraries(visp-feature-traces PRIVATE ${VISP_LIBRARIES})

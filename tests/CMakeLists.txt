find_package(Catch2 2 REQUIRED)
include(Catch)

# Every tests/unit/*.cpp and tests/cli/*.cpp joins one Catch2 executable;
# adding a test file needs no edit here.
file(GLOB IBVS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(ibvs_catch_main OBJECT catch_main.cpp)
target_link_libraries(ibvs_catch_main PUBLIC Catch2::Catch2)

# app/progress.cpp holds a pure formatting function the unit tests check
# (tests/unit/test_progress.cpp); it needs nothing of the app but fmt and the
# checked stderr writer of app/common.cpp.
add_executable(ibvs_tests ${IBVS_TEST_SOURCES} ${PROJECT_SOURCE_DIR}/app/progress.cpp ${PROJECT_SOURCE_DIR}/app/common.cpp
               $<TARGET_OBJECTS:ibvs_catch_main>)
target_link_libraries(ibvs_tests PRIVATE ibvs_lib Catch2::Catch2)
# The test units at -O1 in an optimized build: they are checks, not the hot
# loop (that is the library's, still at -O3), and -O3 would double their compile time.
target_compile_options(ibvs_tests PRIVATE $<$<CONFIG:Release>:-O1>)
# Under the sanitizers the checks are what the sanitizers watch, not a speed:
# -O0 (the library stays at the preset's -O1).
if(IBVS_SANITIZE)
  target_compile_options(ibvs_tests PRIVATE -O0)
endif()
target_include_directories(ibvs_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(ibvs_tests PRIVATE
  IBVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IBVS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  IBVS_BINARY="$<TARGET_FILE:ibvs>")
add_dependencies(ibvs_tests ibvs)
# --warn NoTests: a ctest entry whose filter matches no test case fails instead
# of passing empty (CMake splits a test name at ';', and such halves match nothing).
catch_discover_tests(ibvs_tests EXTRA_ARGS --warn NoTests PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2")

# The JSON Schema in share/ must accept every shipped config (Debian's python3-jsonschema).
find_program(IBVS_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME schema.shipped_configs_validate
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_schema.py
                 ${PROJECT_SOURCE_DIR}/share/schema/config.schema.json ${PROJECT_SOURCE_DIR}/configs)
# ... and say what the program's key tables say (keys, types, choices, ranges), both ways.
add_test(NAME schema.keys_match_validation
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_keys.py
                 ${PROJECT_SOURCE_DIR}/share/schema/config.schema.json $<TARGET_FILE:ibvs>)

# ... and both are generated from those tables: the committed files must be what
# `ibvs keys --schema` and `ibvs keys --markdown` print now.
add_test(NAME schema.generated_is_fresh
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_fresh.py
                 ${PROJECT_SOURCE_DIR}/share/schema/config.schema.json -- $<TARGET_FILE:ibvs> keys --schema)
add_test(NAME docs.config_reference_is_fresh
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/schema/check_fresh.py
                 ${PROJECT_SOURCE_DIR}/docs/config-reference.md -- $<TARGET_FILE:ibvs> keys --markdown)

# share/scripts/include_graph.py (the modules' include graph, docs/architecture.md)
# finds a cycle when there is one.
add_test(NAME layers.include_graph_finds_cycles
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_include_graph.py
                 ${PROJECT_SOURCE_DIR}/share/scripts/include_graph.py)
# The include graph between the modules has no cycle (docs/architecture.md).
add_test(NAME layers.no_include_cycles
         COMMAND ${IBVS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/share/scripts/include_graph.py ${PROJECT_SOURCE_DIR})
# ... nor between experiment's roles: planning < records < engines.
add_test(NAME layers.no_include_cycles_in_experiment
         COMMAND ${IBVS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/share/scripts/include_graph.py --split experiment
                 ${PROJECT_SOURCE_DIR})

# Every file path that README.md, docs/*.md and `ibvs ... --help` name exists
# (Markdown links with their anchors, and repository paths in the text).
add_test(NAME docs.named_paths_exist
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_paths.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:ibvs>)
# The tour and the docs' command sequences run one after the other as written,
# and none is refused (a folder in use, an earlier result, a file there).
add_test(NAME docs.sequences_run_without_refusal
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_sequences.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:ibvs>)
set_tests_properties(docs.sequences_run_without_refusal PROPERTIES TIMEOUT 900)
# The man page ibvs(1) lists what --help lists, and groff reads it cleanly.
add_test(NAME docs.man_page_matches_help
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_man.py $<TARGET_FILE:ibvs>)
# cmake --install gives a working tool (binary, man page, configs, scripts, schema).
add_test(NAME docs.install_is_complete
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_install.py ${PROJECT_BINARY_DIR})
# `ibvs plot` on a real run, mc, sweep and batch: the figures it writes, its exit
# codes, and the gnuplot scripts' (tests/plot/check_plot.py). Skipped when
# Debian's python3-matplotlib is missing.
add_test(NAME plot.figures_of_every_kind
         COMMAND ${IBVS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot/check_plot.py $<TARGET_FILE:ibvs>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(plot.figures_of_every_kind PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "OMP_NUM_THREADS=2"
                     TIMEOUT 600)
# `import ibvs` gives the CLI's numbers: traces, mc and sweep rows, column by
# column and exactly (tests/python/check_module.py). Only when the module is built.
if(TARGET _ibvs)
  add_test(NAME python.module_matches_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/check_module.py $<TARGET_FILE:ibvs>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.module_matches_cli PROPERTIES ENVIRONMENT "PYTHONPATH=${IBVS_PYTHON_DIR};OMP_NUM_THREADS=2")
endif()

# share/scripts/robustness_study.py (docs/robustness.md) runs its three studies
# and prints one row per estimator of each (3 trials per cell here).
add_test(NAME scripts.robustness_study_runs
         COMMAND ${IBVS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/share/scripts/robustness_study.py $<TARGET_FILE:ibvs>
                 --trials 3 --figure ${CMAKE_CURRENT_BINARY_DIR}/robustness-smoke.png)
set_tests_properties(scripts.robustness_study_runs PROPERTIES
  PASS_REGULAR_EXPRESSION "measurement_delay.*\\| `lsq` \\|.*noise.quantization_px.*\\| `observer` \\|.*wrote ")

# share/scripts/consistency_study.py (docs/consistency.md): the default gpf and
# ekf keep a mean NEES within [0.5, 2] on the shipped and the drawn scenes with a
# prior 3x off both ways (20 trials per cell; seeded, so the same on any machine).
add_test(NAME scripts.consistency_defaults_within_bound
         COMMAND ${IBVS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/share/scripts/consistency_study.py $<TARGET_FILE:ibvs>
                 --trials 20 --variants gpf,ekf --check --figure ${CMAKE_CURRENT_BINARY_DIR}/consistency-smoke.png)
set_tests_properties(scripts.consistency_defaults_within_bound PROPERTIES LABELS script)

# share/scripts/observer_basin.py (docs/observer.md, "Basin") runs and prints a basin per scene.
add_test(NAME scripts.observer_basin_runs
         COMMAND ${IBVS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/share/scripts/observer_basin.py $<TARGET_FILE:ibvs> --trials 3)
set_tests_properties(scripts.observer_basin_runs PROPERTIES LABELS script
  PASS_REGULAR_EXPRESSION "far3.5-approach-observer.json` \\| 3.5 \\|.*\\| `configs/visp-tutorial.json` \\| 0")

# Checks of files, docs and Python scripts: a sanitizer adds nothing to them, so
# the asan presets leave them to the Release stage (CMakePresets.json).
set_tests_properties(schema.shipped_configs_validate schema.keys_match_validation schema.generated_is_fresh
                     docs.config_reference_is_fresh layers.include_graph_finds_cycles layers.no_include_cycles
                     layers.no_include_cycles_in_experiment docs.named_paths_exist docs.man_page_matches_help
                     docs.install_is_complete plot.figures_of_every_kind PROPERTIES LABELS script)

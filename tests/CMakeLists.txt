find_package(GTest REQUIRED)
include(GoogleTest)

# Physics and numerics: one executable per subject.
foreach(t so3 factors dynamics integrators turbulence rotors sensing dense_qp)
  add_executable(test_${t} test_${t}.cpp)
  target_link_libraries(test_${t} PRIVATE multilift GTest::gtest_main)
  gtest_discover_tests(test_${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# Scenario files, output writers and the command line.
add_executable(test_scenario_loader test_scenario_loader.cpp)
target_link_libraries(test_scenario_loader PRIVATE multilift GTest::gtest_main)
target_compile_definitions(test_scenario_loader PRIVATE
  MULTILIFT_PROJECT_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(test_scenario_loader DISCOVERY_TIMEOUT 60)

add_executable(test_csv_writer test_csv_writer.cpp)
target_link_libraries(test_csv_writer PRIVATE multilift GTest::gtest_main)
gtest_discover_tests(test_csv_writer DISCOVERY_TIMEOUT 60)

add_executable(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE multilift GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE MULTILIFT_CLI_PATH="$<TARGET_FILE:multilift_cli>"
  MULTILIFT_VERSION_FOR_TEST="${PROJECT_VERSION}" MULTILIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_cli multilift_cli)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The controllers: feedforward against finite differences, singularities, and the
# paper's claims on the shipped scenarios.
foreach(t controller paper_claims reference no_allocation allocation_log simulator estimates environment sweep cables elastic
    hardening env_batch trajectories outcome rigid_body rigid_body_control load_attitude
    load_observer integral_targets allocation point_allocation separation barrier_allocation
    solve_times)
  add_executable(test_${t} test_${t}.cpp)
  target_link_libraries(test_${t} PRIVATE multilift GTest::gtest_main)
  target_compile_definitions(test_${t} PRIVATE MULTILIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
target_link_libraries(test_cables PRIVATE Boost::headers)  # the event root finder, src/sim

# Attitude gains sized to the vehicle: the loop they close, per-vehicle gains, `auto`.
add_executable(test_attitude_gains test_attitude_gains.cpp)
target_link_libraries(test_attitude_gains PRIVATE multilift GTest::gtest_main)
target_compile_definitions(test_attitude_gains PRIVATE MULTILIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_attitude_gains DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Every input the fuzz targets found, and their seeds, through the fuzz harness.
add_executable(test_fuzz_regressions test_fuzz_regressions.cpp)
target_link_libraries(test_fuzz_regressions PRIVATE multilift_fuzz_harness GTest::gtest_main)
target_compile_definitions(test_fuzz_regressions PRIVATE MULTILIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_fuzz_regressions DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Figures (pytest) and the replay page in a real browser (node's test runner driving
# Debian's chromium through playwright-core).
set(_report_env
  "MULTILIFT_BIN=$<TARGET_FILE:multilift_cli>"
  "MULTILIFT_REPLAY_TEMPLATE=${MULTILIFT_REPLAY_TEMPLATE}"
  "MULTILIFT_SCREENSHOT=${CMAKE_BINARY_DIR}/test-artifacts/replay.png")
# In the sanitizer build, Python processes preload its runtime (CMakeLists.txt).
list(APPEND _report_env ${MULTILIFT_SANITIZER_ENV})
add_test(NAME python_figures
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_figures.py)
set_tests_properties(python_figures PROPERTIES ENVIRONMENT "${_report_env}" TIMEOUT 300)
if(NODE_EXECUTABLE)
  add_test(NAME browser_replay
    COMMAND ${NODE_EXECUTABLE} --test ${PROJECT_SOURCE_DIR}/tests/browser/replay.test.mjs)
  set_tests_properties(browser_replay PROPERTIES ENVIRONMENT "${_report_env}" TIMEOUT 300)
endif()

# The JSON Schema of scenario files against every shipped scenario (python3-jsonschema),
# the generated references, and the one-way order of the source folders.
add_test(NAME python_schema
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_schema.py)
set_tests_properties(python_schema PROPERTIES ENVIRONMENT "MULTILIFT_BIN=$<TARGET_FILE:multilift_cli>"
  TIMEOUT 300)
# Every number README.md and docs/*.md quote about a shipped scenario or sweep, against
# fresh runs of the command line (scripts/regenerate-docs rewrites them).
add_test(NAME python_doc_numbers
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_doc_numbers.py)
set_tests_properties(python_doc_numbers PROPERTIES ENVIRONMENT "MULTILIFT_BIN=$<TARGET_FILE:multilift_cli>"
  TIMEOUT 600)
# `make demo`'s loop goes on past a run whose outcome is failed, lost or crashed (some
# scenarios show that) and names them; bad input stops it.
add_test(NAME demo_runs COMMAND bash ${PROJECT_SOURCE_DIR}/tests/demo_runs_test.sh ${PROJECT_SOURCE_DIR})
# No link of README.md and docs/ and no docs/ page a comment cites points at a missing file.
add_test(NAME doc_links
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_doc_links.py)
add_test(NAME layers COMMAND ${MULTILIFT_PYTHON} ${PROJECT_SOURCE_DIR}/tests/check_layers.py
  ${PROJECT_SOURCE_DIR})
# The law's AVX build emits no AVX code that other files' copies could be replaced by
# (src/control/law_avx.cpp).
add_test(NAME law_avx_emits_no_avx_outside_its_namespace
  COMMAND ${MULTILIFT_PYTHON} ${PROJECT_SOURCE_DIR}/tests/check_avx_object.py
  "$<TARGET_OBJECTS:multilift>" COMMAND_EXPAND_LISTS)

# The installed library and its package config, moved, used by a separate project and
# by its own command line.
add_test(NAME package_consumer
  COMMAND ${PROJECT_SOURCE_DIR}/tests/package/run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package_consumer PROPERTIES TIMEOUT 300)

# `pip install --no-build-isolation --no-deps --target DIR .`, then the package used from
# DIR alone: a run, its figures and replay page, `python3 -m multilift run` against the
# command line.
add_test(NAME python_packaging
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_packaging.py)
set_tests_properties(python_packaging PROPERTIES TIMEOUT 900 ENVIRONMENT
  "MULTILIFT_SOURCE_DIR=${PROJECT_SOURCE_DIR};MULTILIFT_BIN=$<TARGET_FILE:multilift_cli>")

# `multilift sweep` from the command line: threads, SIGKILL and resume, a changed file,
# cases reproduced alone (pytest driving the binary).
add_test(NAME python_sweep_cli
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_sweep_cli.py)
set_tests_properties(python_sweep_cli PROPERTIES ENVIRONMENT "MULTILIFT_BIN=$<TARGET_FILE:multilift_cli>;${MULTILIFT_SANITIZER_ENV}" TIMEOUT 600)

# Cables that go slack: bands and events in the figures, the cables figure, the replay
# data and the index, from run folders made with tests/python/cable_fixture.py.
add_test(NAME python_cable_figures
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_cable_figures.py)
set_tests_properties(python_cable_figures PROPERTIES ENVIRONMENT "${_report_env}" TIMEOUT 300)

# A load that is a rigid body: its attitude and attachment points in the run reader and
# the replay data, the attitude figure, from run folders made with
# tests/python/rigid_body_fixture.py.
add_test(NAME python_rigid_body
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_rigid_body.py)
set_tests_properties(python_rigid_body PROPERTIES ENVIRONMENT "${_report_env}" TIMEOUT 300)

# How a flight ended (completed, lost, crashed, failed) in the index, the figures, the
# replay data, multilift.run's Result and the sweep report.
add_test(NAME python_outcome
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_outcome.py)
set_tests_properties(python_outcome PROPERTIES ENVIRONMENT "${_report_env}" TIMEOUT 300)

# The command line under kills, signals, a full disk and input beyond the limits.
add_test(NAME python_hardening_cli
  COMMAND ${MULTILIFT_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python/test_hardening_cli.py)
set_tests_properties(python_hardening_cli PROPERTIES ENVIRONMENT "${_report_env}" TIMEOUT 600)

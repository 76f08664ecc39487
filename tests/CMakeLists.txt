find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests of the pure libraries and the config loader: fast, no processes.
add_executable(unit_tests
  pmlm_plant_test.cpp
  gantry_plant_test.cpp
  cross_coupled_ilc_test.cpp
  trajectory_test.cpp
  inverse_model_feedforward_test.cpp
  pid_controller_test.cpp
  rls_estimator_test.cpp
  state_variable_filter_test.cpp
  adaptive_ripple_feedforward_test.cpp
  p_type_ilc_test.cpp
  metrics_test.cpp
  config_test.cpp
  schema_test.cpp
  roles_test.cpp
  axes_test.cpp
  gantry_test.cpp
  thesis_ch2_test.cpp
  thesis_ch3_test.cpp
  thesis_ch4_test.cpp
  tuning_test.cpp
  thesis_ch5_test.cpp
  thesis_ch6_test.cpp
  results_test.cpp
  report_test.cpp
  plots_test.cpp
  ripple_spectrum_test.cpp
  measurement_noise_test.cpp
  lti_plant_test.cpp
  repetitive_control_test.cpp
  lifted_model_test.cpp
  predictive_ilc_test.cpp
  lpm_plant_test.cpp
  two_inertia_plant_test.cpp
  pid_autotuner_test.cpp
  nonlinear_equivalent_test.cpp
  rbf_network_test.cpp
  reproduction_test.cpp
  progress_test.cpp
  loop_stats_test.cpp
  plant_parts_test.cpp
  realtime_test.cpp
  teardown_watchdog_test.cpp
  actuation_latch_test.cpp
  learning_law_test.cpp
  plants_test.cpp
  zero_phase_filter_test.cpp
  filtered_ilc_test.cpp
  gradient_ilc_test.cpp
  norm_optimal_ilc_test.cpp
  lq_tracking_test.cpp
  model_free_ilc_test.cpp
  model_free_ilc_law_test.cpp
  model_inverse_filter_test.cpp
  journal_test.cpp
  node_support_test.cpp
  verdict_test.cpp
  monitor_test.cpp
  child_process_test.cpp
  text_test.cpp
  run_reader_test.cpp
  web_monitor_test.cpp
  recorded_trial_test.cpp
  learn_series_test.cpp
  archive_test.cpp
  log_test.cpp
  foreign_writers_test.cpp)
target_link_libraries(unit_tests PRIVATE iterum_components iterum_web PkgConfig::HTTPLIB GTest::gtest_main PkgConfig::MATIO)  # matio: reads run.mat back
target_compile_definitions(unit_tests PRIVATE ITERUM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(unit_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS unit)

# Layers point down only (DESIGN.md): fails on an include that points up.
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS unit)

# Integration tests start real processes (build/bin/iterum) with a per-test DDS
# domain id, so ctest -j never mixes two tests' traffic.
set(ITERUM_BIN $<TARGET_FILE:iterum>)
function(iterum_process_test name domain)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -E env ITERUM_BIN=${ITERUM_BIN} ITERUM_DOMAIN=${domain}
            ITERUM_SOURCE_DIR=${CMAKE_SOURCE_DIR}
            bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/${name}.sh)
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS integration SKIP_RETURN_CODE 77)
endfunction()
iterum_process_test(bad_config 101)
iterum_process_test(distributed_matches_inprocess 102)
iterum_process_test(plant_node_per_axis 190)
iterum_process_test(thesis_ch3_ilc 103)
iterum_process_test(realtime_slow_learner 104)
iterum_process_test(interrupt_leaves_no_orphans 105)
iterum_process_test(loopback_only 106)
iterum_process_test(node_failure_is_reported 107)
iterum_process_test(lossy_network_repairs_fast 108)
iterum_process_test(thesis_ch3_rbf_ilc 109)
iterum_process_test(supervisor_restart 110)
iterum_process_test(learning_guard 111)
iterum_process_test(servo_node_death 112)
iterum_process_test(rogue_samples 113)
iterum_process_test(monitor_shows_nodes 114)
iterum_process_test(realtime_supervisor_death 115)
iterum_process_test(controller_resume 116)
iterum_process_test(realtime_own_receive_thread 117)
# Byte-identical results of every shipped config (in process, no DDS; the domain is unused).
iterum_process_test(outputs_unchanged 118)
# Their time is CPU time: outputs_unchanged (every config in full) 96-166 s at load ~3 and
# distributed_matches_inprocess 151 s took past 600 s beside a parallel build (load ~11).
set_tests_properties(outputs_unchanged distributed_matches_inprocess PROPERTIES TIMEOUT 1800)
# Convergence verdicts against the long runs they predict (in process; the domain is unused).
iterum_process_test(verdicts_hold 119)
# DDS Security (SECURITY.md): domains 120-124; uses the test-only probe of tools/.
iterum_process_test(security 120)
iterum_process_test(reproduce_and_version 125)
# A drive node of another vendor as the plant (examples/cyclone_drive): domain 177; skipped
# (exit 77) where Cyclone DDS is missing, failed where it is configured but not built.
iterum_process_test(cyclone_drive 177)
if(TARGET cyclone_drive)
  set_tests_properties(cyclone_drive PROPERTIES ENVIRONMENT "CYCLONE_DRIVE_BIN=$<TARGET_FILE:cyclone_drive>;CYCLONE_DRIVE_EXPECTED=1")
  add_test(NAME cyclone_drive_io COMMAND cyclone_drive_io_test)
  set_tests_properties(cyclone_drive PROPERTIES RUN_SERIAL TRUE)  # its real-time run
endif()
# iterum monitor --web in headless Chromium during a run (skipped without chromium): domain 145.
iterum_process_test(web_monitor_in_browser 145)
# iterum learn through the binary: a series on a simulated target against the in-process run
# (no DDS; a gtest that calls ITERUM_BIN).
add_executable(learn_cli_tests learn_cli_test.cpp)
target_link_libraries(learn_cli_tests PRIVATE iterum_supervisor GTest::gtest_main)
target_compile_definitions(learn_cli_tests PRIVATE ITERUM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_test(NAME learn_matches_inprocess COMMAND ${CMAKE_COMMAND} -E env ITERUM_BIN=${ITERUM_BIN} $<TARGET_FILE:learn_cli_tests>)
set_tests_properties(learn_matches_inprocess PROPERTIES TIMEOUT 600 LABELS integration)
# run.mat read back by Debian's Python (h5py) against the CSVs: domains 140-141.
iterum_process_test(archive_matches_csv 140)
# One log format for every process (core/log), --log-level passed on, --verbose: domain 180.
iterum_process_test(log_format 180)
add_subdirectory(tools)
# Foreign writers on an open domain (SECURITY.md): domain 185; uses the test-only probe.
iterum_process_test(foreign_writers 185)
# Faults told right (issue 18): each role x {kill, freeze past / within the stall timeout} x
# {early, mid-trial, boundary}. Domains 150-153 (three lanes, nodes by hand); the full 27
# cases, label long, run when ITERUM_LONG_TESTS=1 (scripts/test), domains 154-156.
iterum_process_test(fault_matrix 150)
add_test(NAME fault_matrix_full
  COMMAND ${CMAKE_COMMAND} -E env ITERUM_BIN=${ITERUM_BIN} ITERUM_DOMAIN=154 ITERUM_SOURCE_DIR=${CMAKE_SOURCE_DIR}
          FAULT_MATRIX=full bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/fault_matrix.sh)
set_tests_properties(fault_matrix_full PROPERTIES TIMEOUT 900 LABELS "integration;long" SKIP_RETURN_CODE 77)
# Real time is about the wall clock: measured alone, not beside other tests' processes.
# (plant_node_per_axis: its part (2) at 1 kHz, two axis nodes; beside another test it once
# held 571 actuations, wake-ups up to 25 ms late.)
set_tests_properties(realtime_slow_learner realtime_supervisor_death realtime_own_receive_thread plant_node_per_axis
  PROPERTIES RUN_SERIAL TRUE)
# Three hosts as network namespaces (integration/netns_hosts.sh, DEPLOY.md): domains 130-139.
iterum_process_test(multihost_discovery 130)
iterum_process_test(multihost_lossy 131)
iterum_process_test(multihost_link_cut 132)
iterum_process_test(multihost_realtime_lossy_learner 133)
set_tests_properties(multihost_link_cut multihost_realtime_lossy_learner PROPERTIES RUN_SERIAL TRUE)
# Fuzzing (rapidcheck): the config loader and the sample checks, a bounded number of
# cases here; RC_PARAMS="max_success=100000" build/bin/fuzz_tests for a long campaign.
find_package(rapidcheck REQUIRED)
add_library(fuzz_properties OBJECT fuzz_test.cpp)
target_link_libraries(fuzz_properties PUBLIC iterum_components rapidcheck rapidcheck_gtest GTest::gtest_main)
target_compile_definitions(fuzz_properties PRIVATE ITERUM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(fuzz_tests)
target_link_libraries(fuzz_tests PRIVATE fuzz_properties)
gtest_discover_tests(fuzz_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS fuzz ENVIRONMENT "RC_PARAMS=max_success=300")
# No leak in the fuzzed code (issue 6): the same objects linked with LeakSanitizer's
# runtime, which replaces malloc without instrumenting anything (one more link, no
# compile), all properties in one process, 300 cases each; a leak fails the test
# (LSan's exit code 23). The sanitizer build (ITERUM_SANITIZE) checks leaks in every test.
if(NOT ITERUM_SANITIZE)
  add_executable(fuzz_tests_lsan)
  target_link_libraries(fuzz_tests_lsan PRIVATE fuzz_properties)
  target_link_options(fuzz_tests_lsan PRIVATE -fsanitize=leak)
  add_test(NAME fuzz_no_leaks COMMAND fuzz_tests_lsan)
  set_tests_properties(fuzz_no_leaks PROPERTIES LABELS fuzz
    ENVIRONMENT "RC_PARAMS=max_success=300;LSAN_OPTIONS=exitcode=23")
endif()

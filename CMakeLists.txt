cmake_minimum_required(VERSION 3.22)
project(iterum VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)  # core/log: one log line format for every process
find_program(FASTDDSGEN fastddsgen REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)  # Debian ships no CMake config for it
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)  # run.mat (supervisor/archive.hpp); no CMake config either

set(ITERUM_WARNINGS -Wall -Wextra -Wpedantic)

# Sanitizer build (scripts/sanitize, README "Tests"): every target of this project,
# fastddsgen's generated code included, with AddressSanitizer (LeakSanitizer comes with
# it) and UndefinedBehaviorSanitizer; undefined behaviour aborts, so a test fails on it.
# Assertions stay on (-UNDEBUG): Eigen's index and size checks catch what lies inside an
# allocation, where ASan cannot. Third-party libraries stay uninstrumented and link as
# they are: ASan replaces malloc for the whole process. Off in the normal build.
option(ITERUM_SANITIZE "build with -fsanitize=address,undefined (scripts/sanitize)" OFF)
if(ITERUM_SANITIZE)
  # GCC's manual: sanitizers raise false -Wmaybe-uninitialized warnings (std::regex here).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
                      -UNDEBUG -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- pure libraries: no DDS, no YAML, no I/O ---------------------------------------
add_library(iterum_plant plant/pmlm_plant.cpp plant/gantry_plant.cpp plant/lti_plant.cpp plant/lpm_plant.cpp plant/two_inertia_plant.cpp)
target_include_directories(iterum_plant PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(iterum_plant PUBLIC Eigen3::Eigen)
target_compile_options(iterum_plant PRIVATE ${ITERUM_WARNINGS} -Wconversion)

add_library(iterum_learning learning/gradient_ilc.cpp learning/model_inverse_filter.cpp learning/zero_phase_filter.cpp learning/filtered_ilc.cpp learning/cross_coupled_ilc.cpp learning/ripple_spectrum.cpp learning/lifted_model.cpp learning/predictive_ilc.cpp learning/lq_tracking.cpp learning/norm_optimal_ilc.cpp
                           learning/pid_autotuner.cpp learning/nonlinear_equivalent.cpp
                           learning/model_free_ilc.cpp)
target_include_directories(iterum_learning PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(iterum_learning PUBLIC Eigen3::Eigen PRIVATE PkgConfig::FFTW3)
target_compile_options(iterum_learning PRIVATE ${ITERUM_WARNINGS})

# --- IDL -> C++ at build time (never committed) --------------------------------------
set(IDL_OUT ${CMAKE_BINARY_DIR}/generated)
set(IDL_SRC ${CMAKE_SOURCE_DIR}/idl/iterum.idl)
set(IDL_GEN ${IDL_OUT}/iterum.cxx ${IDL_OUT}/iterumPubSubTypes.cxx ${IDL_OUT}/iterum.h ${IDL_OUT}/iterumPubSubTypes.h)
add_custom_command(
  OUTPUT ${IDL_GEN}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${IDL_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${IDL_OUT} ${IDL_SRC}
  DEPENDS ${IDL_SRC}
  COMMENT "fastddsgen idl/iterum.idl"
  VERBATIM)
add_library(iterum_idl ${IDL_OUT}/iterum.cxx ${IDL_OUT}/iterumPubSubTypes.cxx)
target_include_directories(iterum_idl SYSTEM PUBLIC ${IDL_OUT})
target_link_libraries(iterum_idl PUBLIC fastrtps fastcdr)

# --- core: the config schema, the shared trial types and the node roles (no DDS) -------------
add_library(iterum_core core/schema.cpp core/config.cpp core/config_experiment.cpp core/config_plant.cpp
                       core/config_controller.cpp core/config_trajectory.cpp core/config_task.cpp
                       core/config_learning.cpp core/config_dds.cpp core/config_thesis.cpp core/config_files.cpp
                       core/roles.cpp core/plants.cpp core/child_process.cpp core/log.cpp)
target_link_libraries(iterum_core PUBLIC iterum_plant iterum_learning yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog)
target_compile_options(iterum_core PRIVATE ${ITERUM_WARNINGS})

# --- the learning supervisor without DDS: trials, journal, convergence, results, reports ------
add_library(iterum_supervisor supervisor/results.cpp supervisor/experiment.cpp supervisor/identification.cpp
                              supervisor/convergence.cpp supervisor/mimo_convergence.cpp supervisor/frequency_condition.cpp supervisor/tuning.cpp supervisor/reproduction.cpp
                              supervisor/progress.cpp supervisor/journal.cpp supervisor/report.cpp
                              supervisor/run_reader.cpp supervisor/archive.cpp supervisor/plots.cpp supervisor/plots_trials.cpp supervisor/plots_signals.cpp supervisor/render.cpp
                              supervisor/inprocess.cpp supervisor/recorded_trial.cpp supervisor/learn_series.cpp
                              supervisor/laws/registry.cpp supervisor/laws/p_type_ilc_law.cpp
                              supervisor/laws/repetitive_control_law.cpp supervisor/laws/predictive_ilc_law.cpp
                              supervisor/laws/pid_tuner_law.cpp supervisor/laws/filtered_ilc_law.cpp
                              supervisor/laws/gradient_ilc_law.cpp supervisor/laws/norm_optimal_ilc_law.cpp
                              supervisor/laws/model_free_ilc_law.cpp supervisor/laws/per_axis_law.cpp
                              supervisor/laws/cross_coupled_law.cpp)
find_package(Threads REQUIRED)
target_link_libraries(iterum_supervisor PUBLIC iterum_core Threads::Threads PRIVATE PkgConfig::MATIO)
target_compile_options(iterum_supervisor PRIVATE ${ITERUM_WARNINGS})

# --- DDS nodes and launcher ---------------------------------------------------------------
add_library(iterum_components components/realtime.cpp components/qos.cpp components/dds.cpp
                              components/node_support.cpp components/messages.cpp components/plant_node.cpp
                              components/controller_node.cpp components/controller_servo.cpp components/supervisor_node.cpp components/launcher.cpp
                              components/verdict.cpp
                              components/security.cpp components/monitor.cpp
                              components/sample_checks.cpp components/foreign_writers.cpp components/foreign_reports.cpp)
target_link_libraries(iterum_components PUBLIC iterum_supervisor iterum_idl)
target_compile_options(iterum_components PRIVATE ${ITERUM_WARNINGS})

# --- the web monitor (iterum monitor --web): cpp-httplib from Debian, uPlot from npm ----------
# uPlot is fetched at a pinned version and digest into the build tree (scripts/fetch-uplot;
# scripts/lib.sh runs it too) and, with the page, embedded into the binary: an installed
# iterum needs neither the source nor the build tree.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # Debian's is a library: its flags matter
set(ITERUM_WEB_DIR ${CMAKE_BINARY_DIR}/web)
execute_process(COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/fetch-uplot ${ITERUM_WEB_DIR} RESULT_VARIABLE fetch_rc)
if(NOT fetch_rc EQUAL 0)
  message(FATAL_ERROR "scripts/fetch-uplot failed: the web monitor needs uPlot from npm (see the message above)")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scripts/fetch-uplot)
set(ITERUM_WEB_ASSETS
  "/|text/html|${CMAKE_SOURCE_DIR}/components/web/monitor.html"
  "/monitor.js|text/javascript|${CMAKE_SOURCE_DIR}/components/web/monitor.js"
  "/uPlot.iife.min.js|text/javascript|${ITERUM_WEB_DIR}/uplot/dist/uPlot.iife.min.js"
  "/uPlot.min.css|text/css|${ITERUM_WEB_DIR}/uplot/dist/uPlot.min.css"
  "/uPlot.LICENSE.txt|text/plain|${ITERUM_WEB_DIR}/uplot/LICENSE")
set(asset_files "")
set(manifest "")
foreach(a IN LISTS ITERUM_WEB_ASSETS)
  string(REPLACE "|" ";" parts "${a}")
  list(GET parts 2 f)
  list(APPEND asset_files ${f})
  string(APPEND manifest "${a}\n")
endforeach()
file(WRITE ${ITERUM_WEB_DIR}/assets.txt.in "${manifest}")
configure_file(${ITERUM_WEB_DIR}/assets.txt.in ${ITERUM_WEB_DIR}/assets.txt COPYONLY)  # touched only when changed
add_custom_command(
  OUTPUT ${CMAKE_BINARY_DIR}/generated/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DMANIFEST=${ITERUM_WEB_DIR}/assets.txt -DOUT=${CMAKE_BINARY_DIR}/generated/web_assets.cpp
          -P ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${asset_files} ${ITERUM_WEB_DIR}/assets.txt ${CMAKE_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "embedding the web monitor's page and uPlot"
  VERBATIM)
add_library(iterum_web components/web_monitor.cpp ${CMAKE_BINARY_DIR}/generated/web_assets.cpp)
target_link_libraries(iterum_web PUBLIC iterum_components PRIVATE PkgConfig::HTTPLIB)
target_compile_options(iterum_web PRIVATE ${ITERUM_WARNINGS})

# iterum --version: the project version and the git revision, refreshed at every build.
set(ITERUM_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/iterum_version.hpp)
add_custom_target(iterum_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${ITERUM_VERSION_HEADER}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${ITERUM_VERSION_HEADER}
  COMMENT "iterum version header")
add_executable(iterum apps/iterum.cpp apps/reproduce.cpp)
add_dependencies(iterum iterum_version)
target_include_directories(iterum PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(iterum PRIVATE iterum_components iterum_web CLI11::CLI11)
target_compile_options(iterum PRIVATE ${ITERUM_WARNINGS})

# A drive node written against another vendor (examples/cyclone_drive, docs/PLANT-PROTOCOL.md):
# built where Cyclone DDS and its idlc are installed (Debian: cyclonedds-dev, cyclonedds-tools);
# without them the target is absent and its integration test reports skipped.
find_package(CycloneDDS CONFIG QUIET)
find_program(CYCLONE_IDLC idlc)
if(CycloneDDS_FOUND AND CYCLONE_IDLC)
  set(ITERUM_HAVE_CYCLONE ON)
else()
  set(ITERUM_HAVE_CYCLONE OFF)
endif()
option(ITERUM_CYCLONE_EXAMPLE "build examples/cyclone_drive (needs Cyclone DDS)" ${ITERUM_HAVE_CYCLONE})
if(ITERUM_CYCLONE_EXAMPLE)
  if(NOT ITERUM_HAVE_CYCLONE)
    message(FATAL_ERROR "ITERUM_CYCLONE_EXAMPLE: Cyclone DDS not found (Debian: cyclonedds-dev and cyclonedds-tools)")
  endif()
  add_subdirectory(examples/cyclone_drive)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Benchmarks (BENCHMARKS.md): `cmake --build build --target bench` builds and runs them.
add_subdirectory(bench)
# Two-process DDS benchmarks: servo ping-pong and trial-record delivery (domains 200-209).
add_executable(transport_pingpong bench/transport_pingpong.cpp)
add_executable(trial_record_bench bench/trial_record_bench.cpp)
foreach(b transport_pingpong trial_record_bench)
  target_link_libraries(${b} PRIVATE iterum_components)
  target_compile_options(${b} PRIVATE ${ITERUM_WARNINGS})
endforeach()
add_custom_target(bench
  COMMAND learning_updates_bench --benchmark_repetitions=5 --benchmark_min_time=0.2
  COMMAND transport_pingpong --domain 200 --round-trips 20000
  COMMAND trial_record_bench --domain 203 --records 50
  DEPENDS learning_updates_bench transport_pingpong trial_record_bench
  USES_TERMINAL)

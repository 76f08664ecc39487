# Benchmarks (issue 8): not part of the test suite; BENCHMARKS.md says how to run them.
find_package(benchmark REQUIRED)  # Debian: libbenchmark-dev (Google Benchmark 1.7)

add_executable(learning_updates_bench learning_updates_bench.cpp)
target_link_libraries(learning_updates_bench PRIVATE iterum_learning iterum_plant benchmark::benchmark)
target_compile_options(learning_updates_bench PRIVATE ${ITERUM_WARNINGS})

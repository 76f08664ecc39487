# Test-only tools (not installed): iterum_dds_probe plays an outsider on a DDS domain
# for tests/integration/security.sh (SECURITY.md).
add_executable(iterum_dds_probe dds_probe.cpp)
target_link_libraries(iterum_dds_probe PRIVATE iterum_components iterum_idl CLI11::CLI11)
target_compile_options(iterum_dds_probe PRIVATE ${ITERUM_WARNINGS})

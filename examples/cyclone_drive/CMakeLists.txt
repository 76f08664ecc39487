# cyclone_drive: a drive node in C against Cyclone DDS (docs/PLANT-PROTOCOL.md).
# Builds on its own (cmake -S examples/cyclone_drive -B build-drive) or from Iterum's
# top-level CMakeLists.txt (option ITERUM_CYCLONE_EXAMPLE). The C types are generated
# from ../../idl/iterum.idl by Cyclone's idlc at build time, never committed.
cmake_minimum_required(VERSION 3.22)
project(cyclone_drive LANGUAGES C)

find_package(CycloneDDS CONFIG REQUIRED)  # Debian: cyclonedds-dev (idlc: cyclonedds-tools)
find_package(Threads REQUIRED)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)

# idlc_generate() comes with the CycloneDDS package (idlc/Generate.cmake).
idlc_generate(TARGET cyclone_drive_types FILES ${CMAKE_CURRENT_SOURCE_DIR}/../../idl/iterum.idl)

# The simulated drive (the file a user replaces), apart so its test links it alone.
add_library(cyclone_drive_io STATIC drive_io.c)
target_include_directories(cyclone_drive_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cyclone_drive_io PUBLIC m)
target_compile_options(cyclone_drive_io PRIVATE -Wall -Wextra -Wpedantic)

add_executable(cyclone_drive drive.c drive_dds.c)
target_link_libraries(cyclone_drive PRIVATE cyclone_drive_io cyclone_drive_types CycloneDDS::ddsc Threads::Threads m)
target_compile_options(cyclone_drive PRIVATE -Wall -Wextra)

# The simulated drive against hand-computed responses.
add_executable(cyclone_drive_io_test drive_io_test.c)
target_link_libraries(cyclone_drive_io_test PRIVATE cyclone_drive_io)
target_compile_options(cyclone_drive_io_test PRIVATE -Wall -Wextra)

cmake_minimum_required(VERSION 3.25)
project(mesoshock VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Install directories must be known before any subdirectory declares install rules.
include(GNUInstallDirs)

option(MESOSHOCK_BUILD_TESTS "Build the test suite" ON)
option(MESOSHOCK_BUILD_BENCH "Build the benchmarks" ON)
option(MESOSHOCK_BUILD_SERVICE "Build the gRPC server and client" ON)

# Sanitizers for every target, e.g. -DMESOSHOCK_SANITIZE=address,undefined (docs/service.md,
# "Hostile input"). A finding stops the program (no recovery), so a test under them fails.
set(MESOSHOCK_SANITIZE "" CACHE STRING
    "Comma-separated sanitizers to build with: address, undefined, leak, thread (empty: none)")
if(MESOSHOCK_SANITIZE)
  string(REPLACE "," ";" _mesoshock_sanitizers "${MESOSHOCK_SANITIZE}")
  foreach(_s IN LISTS _mesoshock_sanitizers)
    if(NOT _s MATCHES "^(address|undefined|leak|thread)$")
      message(FATAL_ERROR "MESOSHOCK_SANITIZE: unknown sanitizer '${_s}' "
                          "(known: address, undefined, leak, thread)")
    endif()
  endforeach()
  add_compile_options(-fsanitize=${MESOSHOCK_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${MESOSHOCK_SANITIZE})
endif()

# One warning policy for every target of the project.
add_library(mesoshock_warnings INTERFACE)
target_compile_options(mesoshock_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(PNG REQUIRED)  # the tests read figures back with it
# Figures are drawn with cairo (engine/src/output/canvas.hpp says why).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(Threads REQUIRED)

include(cmake/BuildVersion.cmake)

add_subdirectory(engine)
if(MESOSHOCK_BUILD_SERVICE)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(SQLite3 REQUIRED)
  add_subdirectory(proto)
  add_subdirectory(server)
  add_subdirectory(client)
endif()

if(MESOSHOCK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MESOSHOCK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/deploy/CMakeLists.txt)
  add_subdirectory(deploy)
endif()

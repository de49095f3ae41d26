# The engine: materials, theory, scenes, solver and diagnostics. No gRPC, protobuf or SQLite.
file(GLOB_RECURSE MESOSHOCK_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mesoshock_engine STATIC ${MESOSHOCK_ENGINE_SOURCES})
target_include_directories(mesoshock_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mesoshock_engine
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE mesoshock_warnings ${HDF5_C_LIBRARIES} PkgConfig::CAIRO)
target_include_directories(mesoshock_engine PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_options(mesoshock_engine PRIVATE $<$<CONFIG:Release>:-O3>)
# No code here reads floating-point exception flags or errno, so the compiler may evaluate both
# arms of a select and keep one (a branch becomes a vector blend) and inline sqrt without its
# errno call. Neither option changes a computed value: both leave IEEE rounding, operation order
# and signed zeros alone (unlike -ffast-math); the solver's checksums are the same with and
# without them.
target_compile_options(mesoshock_engine PRIVATE -fno-trapping-math -fno-math-errno)
# No fused multiply-add, whatever the target: the baseline and AVX2 builds of the hot loops
# (src/hot_loops.hpp), and a build with -march=native, give the same bits.
target_compile_options(mesoshock_engine PRIVATE -ffp-contract=off)
option(MESOSHOCK_BASELINE_ONLY
       "Compile the hot loops for baseline x86-64 only (no AVX2 clones, no ifunc dispatch)" OFF)
if(MESOSHOCK_BASELINE_ONLY)
  target_compile_definitions(mesoshock_engine PRIVATE MESOSHOCK_BASELINE_ONLY)
endif()
# Profile-guided optimisation of the engine, in two passes driven by scripts/build_pgo.sh:
# GENERATE instruments it, a training run writes the profile, USE rebuilds it with the profile
# (branch layout, inlining and unrolling follow the measured counts). It changes no computed
# value: the floating-point options above still hold, and the solver's checksums are the same
# with and without it (docs/performance.md). A profile from older sources only warns.
set(MESOSHOCK_PGO "OFF" CACHE STRING "Profile-guided optimisation of the engine: OFF, GENERATE or USE")
set_property(CACHE MESOSHOCK_PGO PROPERTY STRINGS OFF GENERATE USE)
set(MESOSHOCK_PGO_DIR "${CMAKE_BINARY_DIR}/pgo-profile" CACHE PATH
    "Directory of the engine's profile (MESOSHOCK_PGO=GENERATE writes it, USE reads it)")
if(MESOSHOCK_PGO STREQUAL "GENERATE")
  # Atomic counters: the solver's loops run on several OpenMP threads.
  target_compile_options(mesoshock_engine PRIVATE -fprofile-generate -fprofile-update=atomic
                                                  -fprofile-dir=${MESOSHOCK_PGO_DIR})
  target_link_options(mesoshock_engine INTERFACE -fprofile-generate)  # libgcov, for every user
elseif(MESOSHOCK_PGO STREQUAL "USE")
  target_compile_options(mesoshock_engine PRIVATE -fprofile-use -fprofile-dir=${MESOSHOCK_PGO_DIR}
                                                  -Wno-missing-profile -Wno-error=coverage-mismatch)
elseif(NOT MESOSHOCK_PGO STREQUAL "OFF")
  message(FATAL_ERROR "MESOSHOCK_PGO must be OFF, GENERATE or USE (got '${MESOSHOCK_PGO}')")
endif()
set_target_properties(mesoshock_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The engine: materials, theory, scenes, solver and diagnostics. No gRPC, protobuf or SQLite.
file(GLOB_RECURSE MESOSHOCK_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mesoshock_engine STATIC ${MESOSHOCK_ENGINE_SOURCES})
target_include_directories(mesoshock_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mesoshock_engine
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX
  PRIVATE mesoshock_warnings ${HDF5_C_LIBRARIES} PNG::PNG)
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
set_target_properties(mesoshock_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)

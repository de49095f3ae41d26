file(GLOB MESOSHOCK_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(MESOSHOCK_BENCH_SOURCES)
  add_executable(mesoshock_bench ${MESOSHOCK_BENCH_SOURCES})
  target_link_libraries(mesoshock_bench PRIVATE mesoshock_engine benchmark::benchmark mesoshock_warnings)
  # The solver benchmarks build and step mesoshock::solver::Solver directly (internal headers).
  target_include_directories(mesoshock_bench PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
endif()

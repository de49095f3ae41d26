# The Slurm executor against a real one-host Slurm cluster the test starts itself (slurmctld,
# slurmd, munged; deploy/bootstrap.sh installs them). One ctest entry, label `slurm`, in the
# default suite: one process starts the cluster once for every case, on fixed ports, so it
# runs alone (RUN_SERIAL). Skipped, saying why, when not root or Slurm is not installed.
if(NOT TARGET mesoshock_service OR NOT TARGET mesoshock-server OR NOT TARGET mesoshock)
  return()
endif()
add_executable(slurm_executor_test slurm_executor_test.cpp)
target_include_directories(slurm_executor_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/service)
target_link_libraries(slurm_executor_test PRIVATE mesoshock_service GTest::gtest
                      mesoshock_warnings)
target_compile_definitions(slurm_executor_test PRIVATE
                           MESOSHOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           MESOSHOCK_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(slurm_executor_test mesoshock-server mesoshock)
add_test(NAME slurm_executor_test COMMAND slurm_executor_test)
set_tests_properties(slurm_executor_test PROPERTIES LABELS slurm TIMEOUT 400 RUN_SERIAL TRUE)
# Without a cluster: the run directory's files, the derived limits, sbatch's messages.
mesoshock_add_test(slurm_files_test SOURCES slurm_files_test.cpp LIBS mesoshock_service
                   LABELS service)
target_include_directories(slurm_files_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/service)

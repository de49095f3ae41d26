# What a user touches: --version, "did you mean", -o as the output format, JSON as programs
# read it, the completion and the man page against the commands, progress and its ETA.
mesoshock_add_test(cli_habits_eta_test SOURCES eta_estimate_test.cpp LIBS mesoshock_engine
                   LABELS cli)
target_include_directories(cli_habits_eta_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
if(TARGET mesoshock AND TARGET mesoshock-server)
  mesoshock_add_test(cli_habits_test SOURCES cli_habits_test.cpp
                     LIBS mesoshock_service mesoshock_build_version nlohmann_json::nlohmann_json
                     LABELS cli TIMEOUT 300)
  target_include_directories(cli_habits_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/service)
  add_dependencies(cli_habits_test mesoshock mesoshock-server)
endif()

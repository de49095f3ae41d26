# Studies through the server and the CLI as processes (tiny beds, fast fidelity: under a minute
# on 2 cores together).
if(TARGET mesoshock AND TARGET mesoshock-server)
  mesoshock_add_test(study_server_test SOURCES study_server_test.cpp
                     LIBS mesoshock_service nlohmann_json::nlohmann_json LABELS service
                     TIMEOUT 300)
  add_dependencies(study_server_test mesoshock mesoshock-server)
endif()

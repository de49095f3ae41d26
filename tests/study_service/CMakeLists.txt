# Studies through the server and the CLI as processes (tiny beds, fast fidelity: under a minute
# on 2 cores together).
if(TARGET mesoshock AND TARGET mesoshock-server)
  mesoshock_add_test(study_server_test SOURCES study_server_test.cpp
                     LIBS mesoshock_service nlohmann_json::nlohmann_json LABELS service
                     TIMEOUT 300)
  add_dependencies(study_server_test mesoshock mesoshock-server)
endif()

# A map study's spec: its transitions' source, the finder's defaults, bad input (no runs).
mesoshock_add_test(study_map_spec_test SOURCES map_spec_test.cpp LIBS mesoshock_service
                   LABELS unit)

# The service: spec validation and conversion, the SQLite store (no server), and the server and
# CLI as processes on a loopback port with a real database in a temporary directory.
if(NOT TARGET mesoshock_service)
  return()
endif()
mesoshock_add_test(service_store_test SOURCES store_test.cpp LIBS mesoshock_service
                   LABELS service)
mesoshock_add_test(service_spec_test SOURCES spec_test.cpp LIBS mesoshock_service
                   LABELS service)
mesoshock_add_test(service_config_test SOURCES config_test.cpp LIBS mesoshock_service
                   LABELS service)
mesoshock_add_test(service_scheduler_test SOURCES scheduler_test.cpp LIBS mesoshock_service
                   LABELS service TIMEOUT 300)
mesoshock_add_test(service_hostile_input_test SOURCES hostile_input_test.cpp
                   LIBS mesoshock_service LABELS service)
# The kind of a JobSpec: the oneof and the flat form of the specs stored before it (their
# values, hashes and JSON unchanged).
mesoshock_add_test(service_job_kind_test SOURCES job_kind_test.cpp LIBS mesoshock_service
                   LABELS service)
# Mutated specs through the JSON reader, the protobuf parser and the validation; under a second,
# so in the default set; `ctest -L fuzz` runs it alone (docs/service.md: under the sanitizers).
# One label: the helper hands LABELS to gtest_discover_tests, which does not keep a list.
mesoshock_add_test(service_spec_fuzz_test SOURCES spec_fuzz_test.cpp LIBS mesoshock_service
                   LABELS fuzz TIMEOUT 600)
if(TARGET mesoshock-server)
  mesoshock_add_test(service_server_test SOURCES server_test.cpp LIBS mesoshock_service
                     LABELS service TIMEOUT 300)
  add_dependencies(service_server_test mesoshock-server)
  mesoshock_add_test(service_disk_full_test SOURCES disk_full_test.cpp LIBS mesoshock_service
                     LABELS service TIMEOUT 300)
  add_dependencies(service_disk_full_test mesoshock-server)
  if(TARGET mesoshock)
    mesoshock_add_test(service_cli_test SOURCES cli_test.cpp
                       LIBS mesoshock_service nlohmann_json::nlohmann_json LABELS service
                       TIMEOUT 300)
    add_dependencies(service_cli_test mesoshock-server mesoshock)
    mesoshock_add_test(service_edges_test SOURCES edges_test.cpp
                       LIBS mesoshock_service nlohmann_json::nlohmann_json LABELS service
                       TIMEOUT 300)
    add_dependencies(service_edges_test mesoshock-server mesoshock)
    mesoshock_add_test(service_particle_map_test SOURCES particle_map_test.cpp
                       LIBS mesoshock_service nlohmann_json::nlohmann_json LABELS service
                       TIMEOUT 120)
    add_dependencies(service_particle_map_test mesoshock-server mesoshock)
  endif()
endif()

# CloverLeaf's benchmark problem, read from tests/scenes/clover_bm_short.json and run at a fifth
# of its resolution: its field summary against CloverLeaf's.
mesoshock_add_test(service_clover_bm_test SOURCES clover_bm_test.cpp LIBS mesoshock_service
                   LABELS solver)

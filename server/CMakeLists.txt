# mesoshock-server and the service library (SQLite store, queue, gRPC service) it is built on.
file(GLOB_RECURSE MESOSHOCK_SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER MESOSHOCK_SERVICE_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
if(MESOSHOCK_SERVICE_SOURCES)
  find_package(OpenSSL REQUIRED)  # libcrypto's SHA-256 (sha256.cpp); gRPC links it too
  add_library(mesoshock_service STATIC ${MESOSHOCK_SERVICE_SOURCES})
  target_include_directories(mesoshock_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(mesoshock_service PUBLIC mesoshock_engine mesoshock_proto SQLite::SQLite3
                        gRPC::grpc++ gRPC::grpc++_reflection Threads::Threads
                        PRIVATE mesoshock_warnings OpenSSL::Crypto)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(mesoshock-server ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  target_link_libraries(mesoshock-server PRIVATE mesoshock_service CLI11::CLI11 mesoshock_warnings
                        mesoshock_build_version)
  install(TARGETS mesoshock-server RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
endif()

# The mesoshock command-line client: local runs and theory in-process, remote jobs over gRPC.
file(GLOB_RECURSE MESOSHOCK_CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(mesoshock ${MESOSHOCK_CLIENT_SOURCES})
target_include_directories(mesoshock PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mesoshock PRIVATE mesoshock_engine CLI11::CLI11 mesoshock_warnings
                      mesoshock_build_version)
if(TARGET mesoshock_service)
  target_link_libraries(mesoshock PRIVATE mesoshock_service)
endif()
install(TARGETS mesoshock RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET mesoshock_service)
  # The connection probe's TLS handshake (remote/connection_probe.cpp).
  find_package(OpenSSL REQUIRED)
  target_link_libraries(mesoshock PRIVATE OpenSSL::SSL)
endif()

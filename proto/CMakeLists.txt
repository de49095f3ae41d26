# The API messages and service, generated once into a library that server and client link.
file(GLOB_RECURSE MESOSHOCK_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mesoshock/*.proto)
add_library(mesoshock_proto STATIC ${MESOSHOCK_PROTOS})
target_link_libraries(mesoshock_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(mesoshock_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
get_target_property(GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin LOCATION)
protobuf_generate(TARGET mesoshock_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET mesoshock_proto LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=${GRPC_CPP_PLUGIN}"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(mesoshock_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

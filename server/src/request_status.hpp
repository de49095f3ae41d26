#pragma once
// A server interceptor that gives the one status gRPC sends with no words a message: a request
// the library could not parse (a string field that is not valid UTF-8, a truncated message)
// is answered INTERNAL with an empty message before any handler runs. It becomes
// INVALID_ARGUMENT naming the rpc and the likely cause. Every other status passes unchanged.
#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <string>

namespace mesoshock::service {

// The replacement for an empty INTERNAL status of `method` ("/mesoshock.v1.Mesoshock/..."),
// or the status itself.
grpc::Status explain_unparsed_request(const grpc::Status& st, const std::string& method);

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
make_request_status_interceptor_factory();

}  // namespace mesoshock::service

// See request_status.hpp.
#include "request_status.hpp"

namespace mesoshock::service {
namespace {

class RequestStatusInterceptor : public grpc::experimental::Interceptor {
 public:
  explicit RequestStatusInterceptor(std::string method) : method_(std::move(method)) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status st = methods->GetSendStatus();
      const grpc::Status explained = explain_unparsed_request(st, method_);
      if (explained.error_code() != st.error_code()) methods->ModifySendStatus(explained);
    }
    methods->Proceed();
  }

 private:
  std::string method_;
};

class RequestStatusFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new RequestStatusInterceptor(info->method() ? info->method() : "");
  }
};

}  // namespace

grpc::Status explain_unparsed_request(const grpc::Status& st, const std::string& method) {
  // The handlers never answer INTERNAL without a message (guarded() always says what failed),
  // so an empty one is the library's parse failure.
  if (st.error_code() != grpc::StatusCode::INTERNAL || !st.error_message().empty()) return st;
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                      method +
                          ": the request could not be parsed as its protobuf message; every "
                          "string field (ids, labels, names) must be valid UTF-8");
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>
make_request_status_interceptor_factory() {
  return std::make_unique<RequestStatusFactory>();
}

}  // namespace mesoshock::service

#pragma once
// Messages as the protobuf JSON mapping with snake_case field names (the form people write
// specs in and the form results are stored and printed in).
#include <google/protobuf/message.h>

#include <string>

namespace mesoshock::service {

// with_defaults prints fields at their default value too (zeros, empty strings).
std::string message_to_json(const google::protobuf::Message& m, bool pretty = false,
                            bool with_defaults = false);
// Throws SpecError (field `what`) on bad JSON or unknown keys, naming the problem.
void message_from_json(const std::string& json, google::protobuf::Message* m,
                       const std::string& what = "spec");

}  // namespace mesoshock::service

// Protobuf JSON mapping with snake_case names. See proto_json.hpp.
#include "proto_json.hpp"

#include <google/protobuf/util/json_util.h>

#include "spec.hpp"

namespace mesoshock::service {

std::string message_to_json(const google::protobuf::Message& m, bool pretty, bool with_defaults) {
  google::protobuf::util::JsonPrintOptions opts;
  opts.preserve_proto_field_names = true;
  opts.add_whitespace = pretty;
  opts.always_print_primitive_fields = with_defaults;
  std::string out;
  const auto st = google::protobuf::util::MessageToJsonString(m, &out, opts);
  if (!st.ok()) throw std::runtime_error("cannot print " + m.GetTypeName() + ": " + st.ToString());
  return out;
}

void message_from_json(const std::string& json, google::protobuf::Message* m,
                       const std::string& what) {
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = false;  // a misspelt key is an error, not a silent default
  const auto st = google::protobuf::util::JsonStringToMessage(json, m, opts);
  if (!st.ok()) {
    throw SpecError(SpecError::Kind::kInvalid, what,
                    what + " is not valid JSON for " + m->GetDescriptor()->name() + ": " +
                        std::string(st.message()));
  }
}

}  // namespace mesoshock::service

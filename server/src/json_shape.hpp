#pragma once
// A strict reading of the protobuf JSON mapping, checked before protobuf's own parser (which
// is lenient: it takes single quotes, "0x10" for 16, an object where an array belongs, and the
// camelCase json_name beside the field name). The text must be RFC 8259 JSON whose keys are
// the messages' snake_case field names and whose values have the field's JSON type:
//   message -> object; repeated -> array; map -> object; string, bytes -> string;
//   bool -> true/false; enum -> its name or an integer; 32-bit integers and floating point ->
//   a JSON number (an integral one for integers; "NaN", "Infinity" pass for validation to
//   refuse by name); 64-bit integers -> a number or a quoted decimal integer (the mapping
//   prints them quoted). null stands for the default.
// google.protobuf.* types (Timestamp, ...) are left to protobuf.
#include <google/protobuf/descriptor.h>

#include <string>

namespace mesoshock::service {

// Throws SpecError naming the path from root ("spec.sizes[0].d_min_um") and what is expected;
// `what` names the text in a syntax error ("spec file scene.json").
void check_json_shape(const std::string& json, const google::protobuf::Descriptor& type,
                      const std::string& what, const std::string& root);

}  // namespace mesoshock::service

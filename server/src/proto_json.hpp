#pragma once
// Messages as the protobuf JSON mapping with snake_case field names (the form people write
// specs in and the form results are stored and printed in).
#include <google/protobuf/message.h>

#include <string>

namespace mesoshock::service {

// User input quoted for an error message, cut to its first max_chars characters (at a UTF-8
// boundary) with its full length named: 'j-0000...' (9000 bytes). Messages echo input, and an
// echo without a bound would make the reply itself too large to deliver.
std::string quote_input(const std::string& s, size_t max_chars = 64);

// A parser's message (which may quote the input at any length) cut to 300 bytes.
std::string cut_library_message(const std::string& message);

// Throws SpecError naming the first string field (prefix.path, map entries by key) that is not
// valid UTF-8. Such a message cannot be delivered: the receiving side refuses to parse it.
void check_utf8_strings(const google::protobuf::Message& m, const std::string& prefix);
// Whether s is well-formed UTF-8 (no overlong forms, surrogates or values above U+10FFFF).
bool is_valid_utf8(const std::string& s);

// The protobuf JSON mapping with two departures that programs reading it expect: 64-bit integers
// are JSON numbers (the mapping makes them strings: "steps": "480"), and a regime is its label
// ("dynamic", as regime_label spells it for tables and SQL too; null when unspecified).
// with_defaults prints fields at their default value too (zeros, empty strings); empty_lists
// prints every absent repeated field as [] and map as {} (a list of nothing is still a list).
// pretty indents by two spaces. A JobSpec, at any depth, is printed in the flat form
// (job_kind.hpp).
std::string message_to_json(const google::protobuf::Message& m, bool pretty = false,
                            bool with_defaults = false, bool empty_lists = false);
// Throws SpecError (field `what`) on bad JSON or unknown keys, naming the problem. Accepts what
// message_to_json prints (regime labels and numeric 64-bit integers) as well as the plain mapping.
// A JobSpec, at any depth and in either form, is read upgraded (job_kind.hpp).
void message_from_json(const std::string& json, google::protobuf::Message* m,
                       const std::string& what = "spec");

}  // namespace mesoshock::service

// See json_shape.hpp.
#include "json_shape.hpp"

#include <nlohmann/json.hpp>
#include <regex>

#include "proto_json.hpp"
#include "spec.hpp"

namespace mesoshock::service {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw SpecError(SpecError::Kind::kInvalid, path, path + " " + what);
}

std::string type_of(const json& v) {
  if (v.is_number()) return "a number " + v.dump();
  if (v.is_string()) return "the string " + quote_input(v.get<std::string>(), 32);
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return v.dump();
}

void check_message(const json& v, const Descriptor& d, const std::string& path);

bool is_64_bit(const FieldDescriptor& f) {
  switch (f.cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT64:
    case FieldDescriptor::CPPTYPE_UINT64:
      return true;
    default:
      return false;
  }
}

void check_scalar(const json& v, const FieldDescriptor& f, const std::string& path) {
  if (v.is_null()) return;
  switch (f.cpp_type()) {
    case FieldDescriptor::CPPTYPE_MESSAGE:
      check_message(v, *f.message_type(), path);
      return;
    case FieldDescriptor::CPPTYPE_STRING:
      if (!v.is_string()) fail(path, "must be a string (got " + type_of(v) + ")");
      return;
    case FieldDescriptor::CPPTYPE_BOOL:
      if (!v.is_boolean()) fail(path, "must be true or false (got " + type_of(v) + ")");
      return;
    case FieldDescriptor::CPPTYPE_ENUM: {
      if (v.is_number_integer()) return;  // the mapping's other form; validation judges it
      if (!v.is_string() || f.enum_type()->FindValueByName(v.get<std::string>()) == nullptr) {
        std::string names;
        for (int i = 0; i < f.enum_type()->value_count(); ++i) {
          names += (i ? ", " : "") + f.enum_type()->value(i)->name();
        }
        fail(path, "must be one of " + names + " (got " + type_of(v) + ")");
      }
      return;
    }
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT:
      // The mapping's words for the non-finite values pass here; validation refuses them
      // with the field's range.
      if (v.is_string()) {
        const std::string w = v.get<std::string>();
        if (w == "NaN" || w == "Infinity" || w == "-Infinity") return;
      }
      if (!v.is_number()) fail(path, "must be a JSON number (got " + type_of(v) + ")");
      return;
    default:  // integers
      break;
  }
  if (v.is_number_integer()) return;
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (x == static_cast<double>(static_cast<long long>(x))) return;
    fail(path, "must be an integer (got " + type_of(v) + ")");
  }
  static const std::regex decimal("-?(0|[1-9][0-9]*)");
  if (is_64_bit(f) && v.is_string() && std::regex_match(v.get<std::string>(), decimal)) return;
  fail(path, std::string("must be an integer JSON number") +
                 (is_64_bit(f) ? " or a quoted decimal integer" : "") + " (got " + type_of(v) +
                 ")");
}

void check_field(const json& v, const FieldDescriptor& f, const std::string& path) {
  if (v.is_null()) return;
  if (f.is_map()) {
    if (!v.is_object()) fail(path, "must be an object of key: value (got " + type_of(v) + ")");
    const FieldDescriptor& value = *f.message_type()->FindFieldByName("value");
    for (const auto& [k, x] : v.items()) check_scalar(x, value, path + "[" + quote_input(k) + "]");
    return;
  }
  if (f.is_repeated()) {
    if (!v.is_array()) fail(path, "must be an array (got " + type_of(v) + ")");
    for (size_t i = 0; i < v.size(); ++i)
      check_scalar(v[i], f, path + "[" + std::to_string(i) + "]");
    return;
  }
  check_scalar(v, f, path);
}

const FieldDescriptor* field_by_json_name(const Descriptor& d, const std::string& key) {
  for (int i = 0; i < d.field_count(); ++i) {
    if (d.field(i)->json_name() == key) return d.field(i);
  }
  return nullptr;
}

std::string known_fields(const Descriptor& d) {
  std::string out;
  for (int i = 0; i < d.field_count(); ++i) out += (i ? ", " : "") + d.field(i)->name();
  return out;
}

void check_message(const json& v, const Descriptor& d, const std::string& path) {
  if (d.file()->package() == "google.protobuf") return;  // well-known types: protobuf's forms
  if (!v.is_object()) {
    fail(path, "must be an object (" + d.name() + ") (got " + type_of(v) + ")");
  }
  for (const auto& [key, value] : v.items()) {
    const FieldDescriptor* f = d.FindFieldByName(key);
    if (f == nullptr) {
      if (const FieldDescriptor* camel = field_by_json_name(d, key)) {
        fail(path + "." + key, "is not a key: use the snake_case name '" + camel->name() + "'");
      }
      fail(path,
           "has no field " + quote_input(key) + " (" + d.name() + " has: " + known_fields(d) + ")");
    }
    check_field(value, *f, path + "." + key);
  }
}

}  // namespace

void check_json_shape(const std::string& text, const Descriptor& type, const std::string& what,
                      const std::string& root) {
  json j;
  try {
    j = json::parse(text);  // strict RFC 8259: no single quotes, comments or trailing commas
  } catch (const json::exception& e) {  // a syntax error, or a number beyond a double
    throw SpecError(SpecError::Kind::kInvalid, what,
                    what + " is not valid JSON: " + cut_library_message(e.what()));
  }
  check_message(j, type, root);
}

}  // namespace mesoshock::service

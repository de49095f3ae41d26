// Protobuf JSON mapping with snake_case names. See proto_json.hpp.
#include "proto_json.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>

#include "job_kind.hpp"
#include "spec.hpp"

namespace mesoshock::service {

std::string quote_input(const std::string& s, size_t max_chars) {
  std::string out = "'";
  if (s.size() <= max_chars) {
    out += s;
    out += '\'';
    return out;
  }
  size_t cut = max_chars;
  // Back up over UTF-8 continuation bytes so that no character is split.
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
  out.append(s, 0, cut);
  out += "...' (";
  out += std::to_string(s.size());
  out += " bytes)";
  return out;
}

std::string cut_library_message(const std::string& message) {
  constexpr size_t kMax = 300;
  if (message.size() <= kMax) return message;
  size_t cut = kMax;
  while (cut > 0 && (static_cast<unsigned char>(message[cut]) & 0xC0) == 0x80) --cut;
  std::string out = message.substr(0, cut);
  out += "... (cut)";
  return out;
}

bool is_valid_utf8(const std::string& s) {
  size_t i = 0;
  const size_t n = s.size();
  while (i < n) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t len = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4;
      cp = c & 0x07;
    } else {
      return false;
    }
    if (i + len > n) return false;
    for (size_t k = 1; k < len; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    static constexpr std::uint32_t kMinForLength[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMinForLength[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

void check_utf8_strings(const google::protobuf::Message& m, const std::string& prefix) {
  using google::protobuf::FieldDescriptor;
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  auto bad = [](const std::string& field) {
    throw SpecError(SpecError::Kind::kInvalid, field, field + " must be valid UTF-8 text");
  };
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const std::string name = prefix + "." + f->name();
    if (f->is_map()) {
      for (int k = 0; k < r->FieldSize(m, f); ++k) {
        const auto& entry = r->GetRepeatedMessage(m, f, k);
        const auto* ed = entry.GetDescriptor();
        const auto* key_f = ed->FindFieldByName("key");
        std::string key;
        if (key_f->cpp_type() == FieldDescriptor::CPPTYPE_STRING) {
          key = entry.GetReflection()->GetString(entry, key_f);
          if (!is_valid_utf8(key)) bad(name + " (a key)");
        }
        check_utf8_strings(entry, name + "[" + quote_input(is_valid_utf8(key) ? key : "") + "]");
      }
    } else if (f->is_repeated()) {
      for (int k = 0; k < r->FieldSize(m, f); ++k) {
        const std::string at = name + "[" + std::to_string(k) + "]";
        if (f->cpp_type() == FieldDescriptor::CPPTYPE_STRING &&
            f->type() == FieldDescriptor::TYPE_STRING) {
          if (!is_valid_utf8(r->GetRepeatedString(m, f, k))) bad(at);
        } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
          check_utf8_strings(r->GetRepeatedMessage(m, f, k), at);
        }
      }
    } else if (f->type() == FieldDescriptor::TYPE_STRING) {
      if (!is_valid_utf8(r->GetString(m, f))) bad(name);
    } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE && r->HasField(m, f)) {
      check_utf8_strings(r->GetMessage(m, f), name);
    }
  }
}

namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using Json = nlohmann::json;

bool is_regime(const FieldDescriptor* f) {
  return f->enum_type() == v1::Regime_descriptor();
}

bool is_64_bit_integer(const FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_INT64:
    case FieldDescriptor::CPPTYPE_UINT64:
      return true;
    default:
      return false;
  }
}

// Well-known types (Timestamp, Duration, ...) have a JSON form of their own: left as printed.
bool is_plain_message(const FieldDescriptor* f) {
  return f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE &&
         f->message_type()->file()->package() != "google.protobuf";
}

Json integer_value(const Json& v, bool is_unsigned) {
  if (!v.is_string()) return v;
  const std::string& s = v.get_ref<const std::string&>();
  try {
    if (is_unsigned) return Json(static_cast<std::uint64_t>(std::stoull(s)));
    return Json(static_cast<std::int64_t>(std::stoll(s)));
  } catch (const std::exception&) {
    return v;  // not a number: left for the parser to name
  }
}

Json regime_out(const Json& v) {
  if (!v.is_string()) return v;
  v1::Regime r{};
  if (!v1::Regime_Parse(v.get<std::string>(), &r)) return v;
  const std::string label = regime_label(r);
  return label.empty() ? Json(nullptr) : Json(label);
}

Json regime_in(const Json& v) {
  if (v.is_null()) return "REGIME_UNSPECIFIED";
  if (!v.is_string()) return v;
  for (int k = v1::Regime_MIN; k <= v1::Regime_MAX; ++k) {
    if (!v1::Regime_IsValid(k)) continue;
    const auto r = static_cast<v1::Regime>(k);
    if (!regime_label(r).empty() && regime_label(r) == v.get<std::string>())
      return v1::Regime_Name(r);
  }
  return v;
}

// Rewrites one field's value (a single value, not a list) in the direction asked.
// What a conversion does: to the output form or back to the plain mapping, whether to add empty
// lists, and (coming back) whether anything was changed.
struct Conversion {
  bool to_output = true;
  bool empty_lists = false;
  bool changed = false;
};

void convert_value(Json& v, const FieldDescriptor* f, Conversion& c);

void convert_message(Json& obj, const Descriptor* d, Conversion& c) {
  if (!obj.is_object()) return;
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    auto it = obj.find(f->name());
    if (it == obj.end()) {
      if (c.to_output && c.empty_lists && f->is_map())
        obj[f->name()] = Json::object();
      else if (c.to_output && c.empty_lists && f->is_repeated())
        obj[f->name()] = Json::array();
      continue;
    }
    Json& v = *it;
    if (f->is_map()) {
      const FieldDescriptor* value_f = f->message_type()->FindFieldByName("value");
      if (v.is_object())
        for (auto& [key, item] : v.items()) convert_value(item, value_f, c);
    } else if (f->is_repeated()) {
      if (v.is_array())
        for (auto& item : v) convert_value(item, f, c);
    } else {
      convert_value(v, f, c);
    }
  }
}

void convert_value(Json& v, const FieldDescriptor* f, Conversion& c) {
  if (is_64_bit_integer(f) && c.to_output) {
    v = integer_value(v, f->cpp_type() == FieldDescriptor::CPPTYPE_UINT64);
  } else if (is_regime(f)) {
    Json converted = c.to_output ? regime_out(v) : regime_in(v);
    c.changed = c.changed || converted != v;
    v = std::move(converted);
  } else if (is_plain_message(f)) {
    convert_message(v, f->message_type(), c);
  }
}

}  // namespace

std::string message_to_json(const google::protobuf::Message& m, bool pretty, bool with_defaults,
                            bool empty_lists) {
  google::protobuf::util::JsonPrintOptions opts;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = with_defaults;
  std::string printed;
  // Specs in JSON are in the flat form (job_kind.hpp): the keys every reader knows.
  std::unique_ptr<google::protobuf::Message> flat;
  if (can_hold_spec(m.GetDescriptor())) {
    flat.reset(m.New());
    flat->CopyFrom(m);
    flatten_specs_in(flat.get());
  }
  const auto st = google::protobuf::util::MessageToJsonString(flat ? *flat : m, &printed, opts);
  if (!st.ok()) throw std::runtime_error("cannot print " + m.GetTypeName() + ": " + st.ToString());
  Json j = Json::parse(printed);
  Conversion c{true, empty_lists, false};
  convert_message(j, m.GetDescriptor(), c);
  return j.dump(pretty ? 2 : -1, ' ', false, Json::error_handler_t::replace);
}

void message_from_json(const std::string& json, google::protobuf::Message* m,
                       const std::string& what) {
  std::string text = json;
  // Regime labels back to the enum names the protobuf parser knows; the text is rewritten only
  // when it held one, so that every other input reaches the protobuf parser exactly as given
  // (its messages name the problem, and numbers keep every digit).
  Json j = Json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (!j.is_discarded() && j.is_object()) {
    Conversion c{false, false, false};
    convert_message(j, m->GetDescriptor(), c);
    if (c.changed) text = j.dump();
  }
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = false;  // a misspelt key is an error, not a silent default
  const auto st = google::protobuf::util::JsonStringToMessage(text, m, opts);
  if (!st.ok()) {
    throw SpecError(SpecError::Kind::kInvalid, what,
                    what + " is not valid JSON for " + m->GetDescriptor()->name() + ": " +
                        cut_library_message(std::string(st.message())));
  }
  upgrade_specs_in(m);
}

}  // namespace mesoshock::service

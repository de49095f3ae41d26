// Protobuf JSON mapping with snake_case names. See proto_json.hpp.
#include "proto_json.hpp"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/util/json_util.h>

#include <cstdint>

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
                        cut_library_message(std::string(st.message())));
  }
}

}  // namespace mesoshock::service

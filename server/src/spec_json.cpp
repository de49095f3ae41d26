// The JSON forms of JobSpec and MaterialParams. Kept apart from the validation so that a
// program that only reads and writes specs (the CLI's flags) links no solver code.
#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_shape.hpp"
#include "spec.hpp"

namespace mesoshock::service {

using Kind = SpecError::Kind;

v1::MaterialParams material_to_proto(const MaterialParams& m) {
  v1::MaterialParams out;
  if (m.eos == EosKind::kIdealGas) {
    out.set_name(m.name);
    out.set_ideal_gamma(m.ideal_gamma);
    return out;
  }
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = true;
  const auto st =
      google::protobuf::util::JsonStringToMessage(material_to_json(m).dump(), &out, opts);
  if (!st.ok()) throw std::runtime_error("material_to_proto: " + st.ToString());
  return out;
}

std::string spec_to_json(const v1::JobSpec& spec, bool pretty) {
  return message_to_json(spec, pretty);
}

v1::JobSpec spec_from_json(const std::string& json) {
  v1::JobSpec spec;
  check_json_shape(json, *v1::JobSpec::descriptor(), "spec", "spec");
  message_from_json(json, &spec, "spec");
  return spec;
}

v1::JobSpec spec_from_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(Kind::kInvalid, "spec", "spec: cannot read file " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  v1::JobSpec spec;
  check_json_shape(ss.str(), *v1::JobSpec::descriptor(), "spec file " + path, "spec");
  message_from_json(ss.str(), &spec, "spec file " + path);
  return spec;
}

}  // namespace mesoshock::service

// Hostile input through the spec paths, deterministically: JobSpec JSON texts and protobuf
// messages mutated from valid seeds (bytes flipped, cut, spliced; numbers swapped for extreme
// values; strings grown to kilobytes; keys respelt), each put through the JSON reader, the
// protobuf parser and the validation. Every input must end either in a spec the engine can take
// or in a SpecError naming a field; nothing else may escape, and no message may grow with the
// input. The seed is fixed (MESOSHOCK_FUZZ_SEED overrides it, MESOSHOCK_FUZZ_ITERATIONS scales
// the run), so a failure names an input that reproduces it.
#include <google/protobuf/stubs/logging.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "mesoshock/theory.hpp"
#include "spec.hpp"
#include "test_specs.hpp"

namespace mesoshock::service {
namespace {

// Longest message any rejection may carry. The inputs reach 20 kB; the messages quote at most
// 64 characters of any input value, the longest fixed text (a list of known fields) is about
// 400 characters, so 2 kB leaves room and still fails for any unbounded echo.
constexpr size_t kMaxMessageBytes = 2048;

// protobuf logs each string it cannot parse as UTF-8; thousands of such lines say nothing here.
void silence_protobuf_log() {
  google::protobuf::SetLogHandler(
      [](google::protobuf::LogLevel, const char*, int, const std::string&) {});
}

std::uint64_t env_or(const char* name, std::uint64_t dflt) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : dflt;
}

std::string read_source(const std::string& rel) {
  std::ifstream in(std::string(MESOSHOCK_SOURCE_DIR) + "/" + rel);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<v1::JobSpec> seeds() {
  std::vector<v1::JobSpec> out;
  out.push_back(test::tiny_powder());
  v1::JobSpec slab;
  slab.mutable_material()->set_name("stainless-steel");
  slab.set_slab(true);
  slab.set_cells(200);
  slab.set_velocity_km_s(1.0);
  (*slab.mutable_labels())["campaign"] = "fuzz";
  out.push_back(slab);
  v1::JobSpec custom = test::tiny_powder(7);
  *custom.mutable_material()->mutable_params() =
      material_to_proto(*find_material("stainless-steel"));
  custom.mutable_sizes(0)->set_weight(2);
  out.push_back(custom);
  for (const char* scene : {"tests/scenes/sod.json", "tests/scenes/interface_disk.json"}) {
    out.push_back(spec_from_json(read_source(scene)));
  }
  return out;
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string json(std::string s) {
    const int n = 1 + pick(4);
    for (int k = 0; k < n; ++k) s = json_once(std::move(s));
    return s;
  }

  std::string bytes(std::string s) {
    const int n = 1 + pick(6);
    for (int k = 0; k < n && !s.empty(); ++k) {
      const size_t at = pick(s.size());
      switch (pick(5)) {
        case 0:
          s[at] = static_cast<char>(s[at] ^ (1 << pick(8)));
          break;
        case 1:
          s.erase(at, 1 + pick(8));
          break;
        case 2:
          s.insert(at, 1, static_cast<char>(pick(256)));
          break;
        case 3:
          s.resize(at);
          break;
        default:
          s.insert(at, s.substr(pick(s.size()), 1 + pick(16)));
          break;
      }
    }
    return s;
  }

  size_t pick(size_t n) {
    return n == 0 ? 0 : std::uniform_int_distribution<size_t>(0, n - 1)(rng_);
  }

 private:
  std::string json_once(std::string s) {
    static const std::vector<std::string> numbers = {"0",
                                                     "-0",
                                                     "1e308",
                                                     "-1e308",
                                                     "4.9e-324",
                                                     "1e300",
                                                     "-1.4",
                                                     "1e-300",
                                                     "2147483648",
                                                     "-2147483649",
                                                     "18446744073709551616",
                                                     "0.95",
                                                     "1",
                                                     "\"0x10\"",
                                                     "\"16\"",
                                                     "\"NaN\"",
                                                     "\"Infinity\"",
                                                     "1.5",
                                                     "null",
                                                     "true",
                                                     "[]",
                                                     "{}"};
    static const std::vector<std::string> tokens = {
        "{", "}", "[", "]", ",", ":", "\"", "'", "\\", "\\u0000", "\xff", "\xc0\xaf", " "};
    if (s.empty()) return "{}";
    const size_t at = pick(s.size());
    switch (pick(8)) {
      case 0: {  // a number (or a value of another type) where a number was
        const size_t b = s.find_first_of("-0123456789", at);
        if (b == std::string::npos) break;
        const size_t e = s.find_first_not_of("-+.0123456789eE", b);
        s.replace(b, (e == std::string::npos ? s.size() : e) - b, numbers[pick(numbers.size())]);
        break;
      }
      case 1:  // a JSON-significant token
        s.insert(at, tokens[pick(tokens.size())]);
        break;
      case 2:
        s.erase(at, 1 + pick(6));
        break;
      case 3: {  // a string value grown to kilobytes
        const size_t q = s.find("\": \"", at);
        if (q == std::string::npos) break;
        s.insert(q + 4, std::string(1000 + pick(9000), static_cast<char>('a' + pick(26))));
        break;
      }
      case 4: {  // a key respelt in camelCase
        const size_t u = s.find('_', at);
        if (u == std::string::npos || u + 1 >= s.size()) break;
        s.erase(u, 1);
        s[u] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[u])));
        break;
      }
      case 5: {  // an array emptied or turned into an object
        const size_t a = s.find('[', at);
        if (a == std::string::npos) break;
        s[a] = pick(2) ? '{' : '[';
        break;
      }
      case 6:  // a span duplicated (repeated keys, nested objects)
        s.insert(at, s.substr(pick(s.size()), 1 + pick(64)));
        break;
      default:
        s.resize(at);
        break;
    }
    return s;
  }

  std::mt19937_64 rng_;
};

struct Tally {
  int accepted = 0, refused = 0;
};

// One input's fate: a spec the engine takes, or a SpecError that names a field within bounds.
// Anything else is a failure, reported with the input that caused it.
void check_spec(const v1::JobSpec& spec, const std::string& input, Tally* t) {
  try {
    const EngineJob job = spec_to_engine(spec);
    ++t->accepted;
    // An accepted spec's size is a finite estimate within the limit, and its JSON form reads
    // back to the same run (the same hash).
    ASSERT_TRUE(std::isfinite(job.estimated_cells) && job.estimated_cells > 0 &&
                job.estimated_cells <= SpecLimits{}.max_cells)
        << job.estimated_cells << " for " << input.substr(0, 400);
    ASSERT_EQ(spec_hash(spec_from_json(spec_to_json(spec))), spec_hash(spec))
        << input.substr(0, 400);
  } catch (const SpecError& e) {
    ++t->refused;
    ASSERT_FALSE(e.field().empty()) << e.what();
    ASSERT_LE(std::string(e.what()).size(), kMaxMessageBytes) << input.substr(0, 400);
  }
}

TEST(SpecFuzz, MutatedJsonSpecsAreAcceptedWholeOrRefusedByField) {
  silence_protobuf_log();
  const std::uint64_t seed = env_or("MESOSHOCK_FUZZ_SEED", 28);
  const std::uint64_t n = env_or("MESOSHOCK_FUZZ_ITERATIONS", 3000);
  Mutator m(seed);
  const auto corpus = seeds();
  Tally t;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string text = m.json(spec_to_json(corpus[m.pick(corpus.size())], m.pick(2) == 0));
    v1::JobSpec spec;
    try {
      spec = spec_from_json(text);
    } catch (const SpecError& e) {
      ++t.refused;
      ASSERT_LE(std::string(e.what()).size(), kMaxMessageBytes)
          << std::string(e.what()).substr(0, 600);
      continue;
    } catch (const std::exception& e) {
      FAIL() << "iteration " << i << ": " << e.what() << " escaped for " << text.substr(0, 400);
    }
    try {
      check_spec(spec, text, &t);
    } catch (const std::exception& e) {
      FAIL() << "iteration " << i << ": " << e.what() << " escaped for " << text.substr(0, 400);
    }
    if (HasFatalFailure()) return;
  }
  std::printf("json: %d accepted, %d refused of %llu\n", t.accepted, t.refused,
              static_cast<unsigned long long>(n));
  // Both outcomes must have been exercised, or the mutations test nothing: with 1-4 mutations
  // per input most are refused, and some leave a valid spec.
  EXPECT_GT(t.accepted, 0);
  EXPECT_GT(t.refused, static_cast<int>(n / 4));
}

TEST(SpecFuzz, MutatedProtobufSpecsAreAcceptedWholeOrRefusedByField) {
  silence_protobuf_log();
  const std::uint64_t seed = env_or("MESOSHOCK_FUZZ_SEED", 28) + 1;
  const std::uint64_t n = env_or("MESOSHOCK_FUZZ_ITERATIONS", 3000);
  Mutator m(seed);
  const auto corpus = seeds();
  Tally t;
  int unparsed = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string wire = m.bytes(corpus[m.pick(corpus.size())].SerializeAsString());
    v1::JobSpec spec;
    if (!spec.ParseFromString(wire)) {  // the transport refuses these before any handler
      ++unparsed;
      continue;
    }
    try {
      check_utf8_strings(spec, "spec");
      check_spec(
          spec,
          "protobuf of " + std::to_string(wire.size()) + " bytes, iteration " + std::to_string(i),
          &t);
    } catch (const SpecError& e) {
      ++t.refused;
      ASSERT_LE(std::string(e.what()).size(), kMaxMessageBytes);
    } catch (const std::exception& e) {
      FAIL() << "iteration " << i << ": " << e.what() << " escaped";
    }
    if (HasFatalFailure()) return;
  }
  std::printf("protobuf: %d accepted, %d refused, %d unparsed of %llu\n", t.accepted, t.refused,
              unparsed, static_cast<unsigned long long>(n));
  EXPECT_GT(t.accepted, 0);
  EXPECT_GT(t.refused + unparsed, static_cast<int>(n / 4));
}

// Material parameters drawn from extreme values: every accepted material gives a finite
// prediction (what Predict returns), every refused one names its field.
TEST(SpecFuzz, ExtremeMaterialParamsGiveFinitePredictionsOrNameTheField) {
  silence_protobuf_log();
  const std::uint64_t seed = env_or("MESOSHOCK_FUZZ_SEED", 28) + 2;
  const std::uint64_t n = env_or("MESOSHOCK_FUZZ_ITERATIONS", 3000);
  Mutator m(seed);
  static const double extremes[] = {0,    -0.0, 1e-300, 4.9e-324, 1e300, -1e300, 1e4, 1e5,
                                    -1.4, 0.5,  2.5,    1e-6,     100,   1e3,    5,   1e308};
  const v1::MaterialParams base = material_to_proto(*find_material("ni-alloy-1"));
  const auto* d = base.GetDescriptor();
  const auto* r = base.GetReflection();
  int accepted = 0, refused = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    v1::MaterialRef ref;
    v1::MaterialParams& p = *ref.mutable_params();
    p = base;
    const int changes = 1 + static_cast<int>(m.pick(3));
    for (int k = 0; k < changes; ++k) {
      const auto* f = d->field(static_cast<int>(m.pick(static_cast<size_t>(d->field_count()))));
      if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE) {
        r->SetDouble(&p, f, extremes[m.pick(std::size(extremes))]);
      } else if (f->cpp_type() == google::protobuf::FieldDescriptor::CPPTYPE_STRING) {
        r->SetString(&p, f, std::string(m.pick(2) ? 70 : 8, 'x'));
      }
    }
    try {
      const MaterialParams mat = material_from_ref(ref, "material");
      ++accepted;
      const double phi = 0.05 + 0.85 * static_cast<double>(m.pick(100)) / 100.0;
      Prediction pr;
      try {
        pr = predict(mat, phi, 20.0 + static_cast<double>(m.pick(5000)));
      } catch (const std::invalid_argument&) {
        continue;  // an ideal gas has no yield to predict from: refused by name upstream
      }
      for (double v : {pr.e_ds, pr.e_dc, pr.p_c1, pr.p_c2, pr.p_st, pr.e_int}) {
        ASSERT_TRUE(std::isfinite(v)) << p.ShortDebugString() << " at porosity " << phi;
      }
    } catch (const SpecError& e) {
      ++refused;
      ASSERT_NE(std::string(e.what()).find("material.params"), std::string::npos) << e.what();
      ASSERT_LE(std::string(e.what()).size(), kMaxMessageBytes);
    }
  }
  std::printf("materials: %d accepted, %d refused of %llu\n", accepted, refused,
              static_cast<unsigned long long>(n));
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);
}

}  // namespace
}  // namespace mesoshock::service

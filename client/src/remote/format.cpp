// Rendering for the remote commands. See format.hpp.
#include "remote/format.hpp"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "mesoshock/theory.hpp"
#include "proto_json.hpp"
#include "spec.hpp"

namespace mesoshock::cli::remote {

using service::job_kind;
using service::JobKind;

std::string to_json(const google::protobuf::Message& m, bool pretty) {
  return service::message_to_json(m, pretty, /*with_defaults=*/false, /*empty_lists=*/true);
}

std::string state_text(v1::JobState s) {
  switch (s) {
    case v1::JOB_STATE_QUEUED:
      return "queued";
    case v1::JOB_STATE_RUNNING:
      return "running";
    case v1::JOB_STATE_SUCCEEDED:
      return "succeeded";
    case v1::JOB_STATE_FAILED:
      return "failed";
    case v1::JOB_STATE_CANCELLED:
      return "cancelled";
    default:
      return "unknown";
  }
}

std::string regime_text(v1::Regime r) {
  const std::string label = service::regime_label(r);
  return label.empty() ? "-" : label;
}

std::string format_number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[64];
  const long long t = std::llround(s);
  if (t < 60) {
    std::snprintf(buf, sizeof buf, "%lld s", t);
  } else if (t < 3600) {
    std::snprintf(buf, sizeof buf, "%lld min %02lld s", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", t / 3600, (t % 3600) / 60);
  }
  return buf;
}

namespace {

std::string time_text(const v1::Job& j, const google::protobuf::Timestamp& t) {
  (void)j;
  if (t.seconds() == 0 && t.nanos() == 0) return "-";
  return google::protobuf::util::TimeUtil::ToString(t);
}

// The material of an upgraded spec; "(scene)" for a scene.
std::string material_text(const v1::JobSpec& s) {
  const JobKind kind = job_kind(s);
  if (kind == JobKind::kScene) return "(scene)";
  const v1::MaterialRef& m =
      kind == JobKind::kSlab ? s.solid_slab().material() : s.powder().material();
  if (m.has_params()) return m.params().name().empty() ? "(custom)" : m.params().name();
  return m.name();
}

std::string labels_text(const v1::JobSpec& s) {
  std::vector<std::string> kv;
  for (const auto& [k, v] : s.labels()) kv.push_back(k + "=" + v);
  std::sort(kv.begin(), kv.end());
  std::string out;
  for (const auto& x : kv) out += (out.empty() ? "" : ",") + x;
  return out.empty() ? "-" : out;
}

void kv(std::ostream& out, const std::string& k, const std::string& v) {
  out << std::left << std::setw(22) << k << " " << v << "\n";
}

}  // namespace

void print_job_table(std::ostream& out, const v1::Job& j) {
  const v1::JobSpec s = service::upgraded_spec(j.spec());  // a server sends the flat form
  kv(out, "id", j.id());
  kv(out, "state", state_text(j.state()));
  if (!j.error().empty()) kv(out, "error", j.error());
  switch (job_kind(s)) {
    case JobKind::kScene:
      kv(out, "kind", "scene");
      break;
    case JobKind::kSlab: {
      const v1::SolidSlabJob& slab = s.solid_slab();
      kv(out, "kind", "slab");
      kv(out, "material", material_text(s));
      kv(out, "velocity", format_number(slab.velocity_km_s()) + " km/s");
      kv(out, "cells", std::to_string(slab.cells()));
      break;
    }
    case JobKind::kPowder: {
      const v1::PowderJob& p = s.powder();
      kv(out, "material", material_text(s));
      kv(out, "porosity", format_number(p.porosity()));
      std::string sizes;
      for (const auto& iv : p.sizes()) {
        sizes += (sizes.empty() ? "" : ", ") + format_number(iv.d_min_um()) + "-" +
                 format_number(iv.d_max_um());
      }
      kv(out, "diameters", sizes + " um");
      kv(out, "velocity", format_number(p.velocity_km_s()) + " km/s");
      kv(out, "particles",
         std::to_string(p.particles_across() ? p.particles_across() : 10) + " across x " +
             std::to_string(p.particles_along() ? p.particles_along() : 5) + " along");
      break;
    }
  }
  kv(out, "labels", labels_text(s));
  kv(out, "priority", std::to_string(s.priority()));
  kv(out, "created", time_text(j, j.created()));
  kv(out, "started", time_text(j, j.started()));
  kv(out, "finished", time_text(j, j.finished()));
  if (j.state() == v1::JOB_STATE_RUNNING) kv(out, "progress", progress_line(j.progress()));
  if (j.has_result()) {
    if (j.result().from_cache()) kv(out, "from cache", "yes, the result of " + j.cached_from());
    kv(out, "regime", regime_text(j.result().regime()));
    kv(out, "p_cal", format_number(j.result().p_cal_gpa()) + " GPa");
    if (!j.result().hdf5_path().empty()) kv(out, "hdf5", j.result().hdf5_path());
  }
  kv(out, "spec hash", j.spec_hash());
}

void print_job_list(std::ostream& out, const std::vector<v1::Job>& jobs) {
  // Fixed-width columns through the stream, so that a row of any length (labels run to
  // 32 x 321 characters) stays whole and ends in its newline.
  auto row = [&out](const std::string& id, const std::string& state, const std::string& material,
                    const std::string& porosity, const std::string& velocity,
                    const std::string& regime, const std::string& created,
                    const std::string& labels) {
    out << std::left << std::setw(16) << id << ' ' << std::setw(10) << state << ' ' << std::setw(18)
        << material << ' ' << std::right << std::setw(8) << porosity << ' ' << std::setw(9)
        << velocity << ' ' << std::left << std::setw(28) << regime << ' ' << std::setw(24)
        << created << ' ' << labels << '\n';
  };
  row("ID", "STATE", "MATERIAL", "POROSITY", "VEL_KM_S", "REGIME", "CREATED", "LABELS");
  for (const auto& j : jobs) {
    const v1::JobSpec s = service::upgraded_spec(j.spec());  // a server sends the flat form
    const JobKind kind = job_kind(s);
    row(j.id(), state_text(j.state()), material_text(s),
        kind == JobKind::kPowder ? format_number(s.powder().porosity()) : "-",
        kind == JobKind::kPowder ? format_number(s.powder().velocity_km_s())
        : kind == JobKind::kSlab ? format_number(s.solid_slab().velocity_km_s())
                                 : "-",
        j.has_result() ? regime_text(j.result().regime()) : "-", time_text(j, j.created()),
        labels_text(s));
  }
}

void print_regime_certainty(std::ostream& out, const v1::JobResult& r, int value_width) {
  if (r.regime_certainty().empty()) return;  // not a powder run, or stored before it was kept
  auto key = [&](const char* k) { out << std::left << std::setw(22) << k << " "; };
  if (!std::isfinite(r.regime_margin())) {
    key("regime_certainty");
    out << r.regime_certainty() << "\n";
    return;
  }
  key("e_mkin/e_ds");
  out << std::right << std::setw(value_width) << format_number(r.e_mkin_over_e_ds(), 3)
      << " (the classifier's ratio)\n";
  key("regime_margin");
  char margin[32];
  std::snprintf(margin, sizeof margin, "%+.3f", r.regime_margin());
  out << std::right << std::setw(value_width) << margin << " ln(ratio / "
      << format_number(r.regime_threshold(), 2) << "): " << r.regime_certainty() << "\n";
  // One run is one packing in one bed: the label that reproduces the paper's (22 of 22) is the
  // majority of 4 packings in the validation's beds; one run in the default bed gives 19 of 22
  // (docs/studies.md, "One run's certainty").
  key("");
  out << (std::abs(r.regime_margin()) < kPackingSpreadLog
              ? "inside the packings' spread (+-0.16): another packing may take the other label;\n"
              : "one packing: its label can still differ from the paper's (the bed's bias);\n");
  key("");
  out << "the paper's answer: mesoshock ensemble --seeds 4 --bed-sides cut --particles-along 20\n";
}

void print_result_table(std::ostream& out, const v1::JobResult& r) {
  auto row = [&](const char* k, double v, const char* unit) {
    out << std::left << std::setw(22) << k << " " << std::right << std::setw(14)
        << format_number(v, 6) << " " << unit << "\n";
  };
  out << std::left << std::setw(22) << "regime"
      << " " << regime_text(r.regime()) << "\n";
  row("p_st", r.p_st_gpa(), "GPa");
  row("p_cal", r.p_cal_gpa(), "GPa");
  row("rho_final", r.rho_final_g_cc(), "g/cm^3");
  row("e_int", r.e_int_kj_kg(), "kJ/kg of solid at rho_s (the tables' measure)");
  row("e_int per mass", r.e_int_per_mass_kj_kg(), "kJ/kg");
  row("e_mkin", r.e_mkin_kj_kg(), "kJ/kg");
  row("e_d", r.e_d_kj_kg(), "kJ/kg");
  print_regime_certainty(out, r);
  row("shock_width/d", r.shock_width_over_d(), "");
  row("achieved_porosity", r.achieved_porosity(), "");
  row("us", r.us_km_s(), "km/s");
  // Slab runs with strength: the elastic and plastic waves apart (us is the plastic one).
  if (r.us_elastic_km_s() != 0) row("us_elastic", r.us_elastic_km_s(), "km/s");
  if (r.us_plastic_km_s() != 0 && r.us_elastic_km_s() != 0)
    row("us_plastic", r.us_plastic_km_s(), "km/s");
  if (r.hel_gpa() != 0) row("hel", r.hel_gpa(), "GPa");
  row("wall", r.stats().wall_s(), "s");
  row("steps", static_cast<double>(r.stats().steps()), "");
  row("cell_updates/s", r.stats().cell_updates_per_s(), "");
  // 0: a result stored before revisions were recorded (or by an older server).
  if (r.results_revision() > 0) row("results_revision", r.results_revision(), "");
  if (!r.hdf5_path().empty())
    out << std::left << std::setw(22) << "hdf5"
        << " " << r.hdf5_path() << "\n";
  if (r.from_cache())
    out << std::left << std::setw(22) << "from_cache"
        << " yes\n";
}

double densification_front_um(const v1::ProfileFrame& f) {
  const int n = std::min(f.y_um_size(), f.density_g_cc_size());
  if (n == 0) return 0;
  // A powder bed: walk up from the first point inside the bed (porosity < 0.95) while the
  // porosity stays below half the bed's initial porosity (its largest value inside the bed).
  if (f.porosity_size() >= n) {
    double phi_bed = 0;
    int first = -1;
    for (int i = 0; i < n; ++i) {
      if (f.porosity(i) < 0.95) {
        phi_bed = std::max(phi_bed, f.porosity(i));
        if (first < 0) first = i;
      }
    }
    if (first >= 0 && phi_bed > 0.02) {
      double front = 0;
      for (int i = first; i < n && f.porosity(i) <= 0.5 * phi_bed; ++i) front = f.y_um(i);
      return front;
    }
  }
  // A solid: the highest point where the density has risen past halfway to its peak.
  double lo = f.density_g_cc(0), hi = f.density_g_cc(0);
  for (int i = 0; i < n; ++i) {
    lo = std::min(lo, f.density_g_cc(i));
    hi = std::max(hi, f.density_g_cc(i));
  }
  if (hi - lo <= 1e-9 * std::max(1.0, hi)) return 0;  // nothing compressed yet
  const double mid = 0.5 * (lo + hi);
  double front = 0;
  for (int i = 0; i < n; ++i) {
    if (f.density_g_cc(i) >= mid) front = std::max(front, f.y_um(i));
  }
  return front;
}

std::string frame_summary(const v1::ProfileFrame& f) {
  auto peak = [](const google::protobuf::RepeatedField<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, x);
    return m;
  };
  return "frame t=" + format_number(f.time_us()) +
         " us: front y=" + format_number(densification_front_um(f)) + " um, peak E_tkin " +
         format_number(peak(f.e_tkin_kj_kg())) + " E_int " + format_number(peak(f.e_int_kj_kg())) +
         " E_mkin " + format_number(peak(f.e_mkin_kj_kg())) + " kJ/kg";
}

std::string progress_line(const v1::Progress& p) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%5.1f%%  t=%s us  steps %lld  %s cells/s  ETA %s",
                100.0 * p.fraction(), format_number(p.time_us()).c_str(),
                static_cast<long long>(p.steps()), format_number(p.cell_updates_per_s(), 3).c_str(),
                p.fraction() > 0 ? format_duration(p.eta_s()).c_str() : "?");
  return buf;
}

std::string progress_bar(const v1::Progress& p, int width) {
  const int filled = std::clamp(static_cast<int>(std::lround(p.fraction() * width)), 0, width);
  std::string bar;
  bar.reserve(static_cast<size_t>(width) + 96);
  bar += '[';
  bar.append(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(width - filled), '.');
  bar += "] ";
  bar += progress_line(p);
  return bar;
}

void write_profiles_csv(std::ostream& out, const std::vector<v1::ProfileFrame>& frames) {
  out << "frame,time_us,y_um,e_tkin_kj_kg,e_int_kj_kg,e_mkin_kj_kg,e_macro_kj_kg,pressure_gpa,"
         "density_g_cc,spin_1_us,porosity,velocity_km_s\n";
  out << std::setprecision(10);
  for (size_t k = 0; k < frames.size(); ++k) {
    const auto& f = frames[k];
    auto at = [](const google::protobuf::RepeatedField<double>& v, int i) {
      return i < v.size() ? v.Get(i) : 0.0;
    };
    for (int i = 0; i < f.y_um_size(); ++i) {
      out << k << ',' << f.time_us() << ',' << f.y_um(i) << ',' << at(f.e_tkin_kj_kg(), i) << ','
          << at(f.e_int_kj_kg(), i) << ',' << at(f.e_mkin_kj_kg(), i) << ','
          << at(f.e_macro_kj_kg(), i) << ',' << at(f.pressure_gpa(), i) << ','
          << at(f.density_g_cc(), i) << ',' << at(f.spin_1_us(), i) << ',' << at(f.porosity(), i)
          << ',' << at(f.velocity_km_s(), i) << '\n';
    }
  }
}

void write_profiles_json(std::ostream& out, const std::vector<v1::ProfileFrame>& frames) {
  out << "{\"frames\": [";
  for (size_t k = 0; k < frames.size(); ++k) out << (k ? ",\n" : "\n") << to_json(frames[k], false);
  out << "\n]}\n";
}

}  // namespace mesoshock::cli::remote

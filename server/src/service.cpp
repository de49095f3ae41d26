// gRPC service. See service.hpp.
#include "service.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "job_kind.hpp"
#include "log.hpp"
#include "mesoshock/general_scene.hpp"
#include "mesoshock/output.hpp"
#include "mesoshock/theory.hpp"
#include "mesoshock/units.hpp"
#include "particle_map.hpp"
#include "spec.hpp"

namespace mesoshock::service {

using grpc::Status;
using grpc::StatusCode;
using Clock = std::chrono::steady_clock;

bool RateLimiter::allow(const std::string& key) {
  return allow(key, Clock::now());
}

bool RateLimiter::allow(const std::string& key, Clock::time_point now) {
  if (rate_ <= 0) return true;
  std::lock_guard lock(mu_);
  auto [it, fresh] = buckets_.try_emplace(key, Bucket{burst_, now});
  Bucket& b = it->second;
  if (!fresh) {
    const double dt = std::chrono::duration<double>(now - b.last).count();
    b.tokens = std::min(burst_, b.tokens + dt * rate_);
    b.last = now;
  }
  if (b.tokens < 1.0) return false;
  b.tokens -= 1.0;
  return true;
}

std::string peer_host(const std::string& peer) {
  if (peer.rfind("ipv4:", 0) == 0 || peer.rfind("ipv6:", 0) == 0) {
    const auto colon = peer.rfind(':');
    if (colon != std::string::npos && colon > 4) return peer.substr(0, colon);
  }
  return peer;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  // Runs over the longer string whatever the contents; the length difference is folded in.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

std::string bearer_credentials(const std::string& authorization) {
  // RFC 7235 section 2.1: the scheme is a case-insensitive token, then one or more spaces.
  static const std::string scheme = "bearer";
  if (authorization.size() <= scheme.size()) return "";
  for (size_t i = 0; i < scheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != scheme[i]) return "";
  }
  size_t at = scheme.size();
  if (authorization[at] != ' ') return "";
  while (at < authorization.size() && authorization[at] == ' ') ++at;
  return authorization.substr(at);
}

size_t list_page_budget(long long max_message_bytes) {
  // Room for the response's own framing and the page token besides the jobs.
  const long long reserve = 4096;
  return static_cast<size_t>(std::max(1LL, max_message_bytes - reserve));
}

namespace {

// A job or a study as it goes out: its specs in the flat form (job_kind.hpp), which a client
// built before the oneof reads too.
v1::Job wire_job(const JobRecord& r) {
  v1::Job j = job_to_proto(r);
  flatten_specs_in(&j);
  return j;
}
v1::Study wire_study(v1::Study s) {
  flatten_specs_in(&s);
  return s;
}

Status spec_status(const SpecError& e) {
  return Status(e.kind() == SpecError::Kind::kTooLarge ? StatusCode::RESOURCE_EXHAUSTED
                                                       : StatusCode::INVALID_ARGUMENT,
                e.what());
}

// Runs a handler body, mapping the exceptions of the lower layers to status codes.
template <class F>
Status guarded(const char* rpc, F&& body) {
  try {
    return body();
  } catch (const SpecError& e) {
    return spec_status(e);
  } catch (const QueueFull& e) {
    return Status(StatusCode::RESOURCE_EXHAUSTED, e.what());
  } catch (const ShuttingDown& e) {
    return Status(StatusCode::UNAVAILABLE, e.what());
  } catch (const OutOfSpace& e) {
    return Status(StatusCode::RESOURCE_EXHAUSTED, e.what());
  } catch (const StoreFull& e) {
    log_error("rpc_error", {{"rpc", rpc}, {"error", e.what()}});
    return Status(StatusCode::RESOURCE_EXHAUSTED,
                  std::string(rpc) + ": the server's database disk is full: " + e.what());
  } catch (const std::exception& e) {
    log_error("rpc_error", {{"rpc", rpc}, {"error", e.what()}});
    return Status(StatusCode::INTERNAL, std::string(rpc) + ": internal error: " + e.what());
  }
}

}  // namespace

MesoshockService::MesoshockService(Store& store, Scheduler& scheduler, ServiceOptions options)
    : store_(store),
      scheduler_(scheduler),
      opt_(std::move(options)),
      limiter_(opt_.submit_rate_per_s, opt_.submit_burst) {}

Status MesoshockService::authorize(grpc::ServerContext* ctx) const {
  if (opt_.token.empty()) return Status::OK;
  const auto& md = ctx->client_metadata();
  auto it = md.find("authorization");
  if (it == md.end()) {
    return Status(StatusCode::UNAUTHENTICATED,
                  "this server requires a token: send 'authorization: Bearer <token>' "
                  "(mesoshock --token-file FILE)");
  }
  const std::string given(it->second.data(), it->second.size());
  if (!constant_time_equal(bearer_credentials(given), opt_.token)) {
    return Status(StatusCode::UNAUTHENTICATED, "the token is not valid for this server");
  }
  return Status::OK;
}

Status MesoshockService::find(const std::string& id, JobRecord* out) {
  if (id.empty()) return Status(StatusCode::INVALID_ARGUMENT, "id is required");
  auto r = store_.get(id);
  if (!r) return Status(StatusCode::NOT_FOUND, "job " + quote_input(id) + " not found");
  *out = scheduler_.with_live_progress(std::move(*r));
  return Status::OK;
}

Status MesoshockService::SubmitJob(grpc::ServerContext* ctx, const v1::SubmitJobRequest* req,
                                   v1::Job* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("SubmitJob", [&]() -> Status {
    if (shutting_down_ || !scheduler_.accepting()) {
      return Status(StatusCode::UNAVAILABLE,
                    "the server is shutting down; submit again after restart");
    }
    const std::string peer = peer_host(ctx->peer());
    if (!limiter_.allow(peer)) {
      return Status(StatusCode::RESOURCE_EXHAUSTED,
                    "submission rate limit exceeded for " + peer + " (" +
                        std::to_string(static_cast<int>(opt_.submit_rate_per_s)) +
                        "/s); slow down and retry");
    }
    if (!req->has_spec()) {
      return Status(StatusCode::INVALID_ARGUMENT, "spec is required (SubmitJobRequest.spec)");
    }
    *out = wire_job(scheduler_.submit(req->spec()));
    return Status::OK;
  });
}

Status MesoshockService::GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req,
                                v1::Job* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("GetJob", [&]() -> Status {
    JobRecord r;
    if (auto st = find(req->id(), &r); !st.ok()) return st;
    *out = wire_job(r);
    return Status::OK;
  });
}

Status MesoshockService::ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* req,
                                  v1::ListJobsResponse* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("ListJobs", [&]() -> Status {
    JobFilter f;
    if (req->state() != v1::JOB_STATE_UNSPECIFIED) {
      f.state = state_from_proto(req->state());
      if (!f.state) {
        return Status(StatusCode::INVALID_ARGUMENT,
                      "state must be one of JOB_STATE_QUEUED, JOB_STATE_RUNNING, "
                      "JOB_STATE_SUCCEEDED, JOB_STATE_FAILED, JOB_STATE_CANCELLED (got " +
                          std::to_string(req->state()) + ")");
      }
    }
    for (const auto& [k, v] : req->labels()) f.labels[k] = v;
    f.material = req->material();
    if (req->page_size() < 0 || req->page_size() > 1000) {
      return Status(StatusCode::INVALID_ARGUMENT, "page_size must be in [0, 1000] (got " +
                                                      std::to_string(req->page_size()) + ")");
    }
    const int page = req->page_size() == 0 ? 50 : req->page_size();
    if (!req->page_token().empty()) {
      try {
        size_t used = 0;
        f.before_seq = std::stoll(req->page_token(), &used);
        if (used != req->page_token().size() || f.before_seq <= 0) throw std::invalid_argument("");
      } catch (const std::exception&) {
        return Status(StatusCode::INVALID_ARGUMENT,
                      "page_token is not one this server returned (got " +
                          quote_input(req->page_token()) + ")");
      }
    }
    f.limit = page + 1;  // one more tells whether there is a next page
    auto rows = store_.list(f);
    const size_t budget = list_page_budget(opt_.max_message_bytes);
    size_t bytes = 0, taken = 0;
    std::int64_t last_seq = 0;
    // A page ends at page_size rows or when the next row would take it past the byte budget,
    // whichever comes first (a page always holds one row, which fits: a job is a few tens of
    // kilobytes at most).
    for (; taken < rows.size() && static_cast<int>(taken) < page; ++taken) {
      const std::int64_t seq = rows[taken].seq;
      v1::Job job = wire_job(scheduler_.with_live_progress(std::move(rows[taken])));
      const size_t cost = job.ByteSizeLong() + kListEntryOverheadBytes;
      if (taken > 0 && bytes + cost > budget) break;
      bytes += cost;
      last_seq = seq;
      *out->add_jobs() = std::move(job);
    }
    if (taken < rows.size()) out->set_next_page_token(std::to_string(last_seq));
    return Status::OK;
  });
}

Status MesoshockService::CancelJob(grpc::ServerContext* ctx, const v1::CancelJobRequest* req,
                                   v1::Job* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("CancelJob", [&]() -> Status {
    if (req->id().empty()) return Status(StatusCode::INVALID_ARGUMENT, "id is required");
    auto r = scheduler_.cancel(req->id());
    if (!r) return Status(StatusCode::NOT_FOUND, "job " + quote_input(req->id()) + " not found");
    *out = wire_job(scheduler_.with_live_progress(std::move(*r)));
    return Status::OK;
  });
}

Status MesoshockService::WatchJob(grpc::ServerContext* ctx, const v1::WatchJobRequest* req,
                                  grpc::ServerWriter<v1::WatchEvent>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("WatchJob", [&]() -> Status {
    // The version is read before the job, so no change between the two is missed.
    std::uint64_t seen = scheduler_.version(req->id());
    JobRecord r;
    if (auto st = find(req->id(), &r); !st.ok()) return st;
    const Status gone(StatusCode::CANCELLED, "the client went away");
    int last_frame = -1;
    auto send_frames = [&]() -> bool {
      for (auto& f : store_.frames(scheduler_.frames_source(r.id), last_frame)) {
        v1::WatchEvent ev;
        *ev.mutable_frame() = std::move(f.frame);
        if (!writer->Write(ev)) return false;
        last_frame = f.seq;
      }
      return true;
    };
    auto send_job = [&]() -> bool {
      v1::WatchEvent ev;
      *ev.mutable_job() = wire_job(r);
      return writer->Write(ev);
    };
    // First what is stored so far, then the job as it stands.
    if (!send_frames() || !send_job()) return gone;
    JobState last_state = r.state;
    std::int64_t last_steps = r.progress.steps();
    double last_fraction = r.progress.fraction();
    while (!is_terminal(r.state)) {
      if (ctx->IsCancelled()) return gone;
      if (shutting_down_ || scheduler_.stopped()) {
        return Status(StatusCode::UNAVAILABLE,
                      "the server is shutting down; watch again after restart");
      }
      const std::uint64_t v = scheduler_.wait_change(r.id, seen, opt_.watch_poll);
      if (v == seen) continue;
      seen = v;
      auto fresh = store_.get(r.id);
      if (!fresh) return Status(StatusCode::NOT_FOUND, "job '" + r.id + "' disappeared");
      r = scheduler_.with_live_progress(std::move(*fresh));
      if (r.state == JobState::kQueued && last_state == JobState::kRunning) {
        last_frame = -1;  // requeued: its frames were dropped and will come again
      }
      if (!send_frames()) return gone;
      if (r.state == JobState::kRunning &&
          (r.progress.steps() != last_steps || r.progress.fraction() != last_fraction)) {
        v1::WatchEvent ev;
        *ev.mutable_progress() = r.progress;
        if (!writer->Write(ev)) return gone;
        last_steps = r.progress.steps();
        last_fraction = r.progress.fraction();
      }
      if (r.state != last_state) {
        if (!send_job()) return gone;
        last_state = r.state;
      }
    }
    return Status::OK;
  });
}

Status MesoshockService::GetProfiles(grpc::ServerContext* ctx, const v1::GetProfilesRequest* req,
                                     grpc::ServerWriter<v1::ProfileFrame>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("GetProfiles", [&]() -> Status {
    JobRecord r;
    if (auto st = find(req->id(), &r); !st.ok()) return st;
    for (const auto& f : store_.frames(r.id)) {
      if (ctx->IsCancelled() || !writer->Write(f.frame)) {
        return Status(StatusCode::CANCELLED, "the client went away");
      }
    }
    return Status::OK;
  });
}

Status MesoshockService::GetParticleMap(grpc::ServerContext* ctx,
                                        const v1::GetParticleMapRequest* req,
                                        v1::ParticleMap* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("GetParticleMap", [&]() -> Status {
    JobRecord r;
    if (auto st = find(req->id(), &r); !st.ok()) return st;
    const std::string job = "job '" + r.id + "' (" + state_name(r.state) + ")";
    if (!is_terminal(r.state)) {
      return Status(StatusCode::FAILED_PRECONDITION,
                    job + " has not finished; its particle map is written when it succeeds");
    }
    if (r.state != JobState::kSucceeded || r.hdf5_path.empty()) {
      return Status(StatusCode::NOT_FOUND, job + " has no fields file");
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(r.hdf5_path, ec)) {
      return Status(StatusCode::NOT_FOUND,
                    job + ": its fields file " + r.hdf5_path + " is no longer on the server");
    }
    try {
      *out = particle_map_to_proto(r.id, read_hdf5_last_fields(r.hdf5_path, {"material"}));
    } catch (const std::runtime_error& e) {
      log_error("particle_map_unreadable", {{"job", r.id}, {"error", e.what()}});
      return Status(StatusCode::DATA_LOSS, job + ": " + e.what());
    }
    // Refused here with the remedy, rather than by the transport with a bare size.
    const size_t bytes = out->ByteSizeLong();
    if (static_cast<long long>(bytes) > opt_.max_message_bytes) {
      out->Clear();
      return Status(StatusCode::RESOURCE_EXHAUSTED,
                    job + ": its particle map (" + std::to_string(bytes) +
                        " bytes) exceeds the server's max-message-bytes (" +
                        std::to_string(opt_.max_message_bytes) + "); raise it to fetch this map");
    }
    return Status::OK;
  });
}

Status MesoshockService::GetFieldsFile(grpc::ServerContext* ctx,
                                       const v1::GetFieldsFileRequest* req,
                                       grpc::ServerWriter<v1::FieldsFileChunk>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("GetFieldsFile", [&]() -> Status {
    JobRecord r;
    if (auto st = find(req->id(), &r); !st.ok()) return st;
    const std::string job = "job '" + r.id + "' (" + state_name(r.state) + ")";
    if (!is_terminal(r.state))
      return Status(StatusCode::FAILED_PRECONDITION,
                    job + " has not finished; its fields file is written when it succeeds");
    if (r.state != JobState::kSucceeded || r.hdf5_path.empty())
      return Status(StatusCode::NOT_FOUND, job + " has no fields file");
    // The file is published by rename when whole, so the one opened here stays whole however
    // long the transfer takes.
    std::ifstream in(r.hdf5_path, std::ios::binary);
    std::error_code ec;
    const auto size = std::filesystem::file_size(r.hdf5_path, ec);
    if (!in || ec)
      return Status(StatusCode::NOT_FOUND,
                    job + ": its fields file " + r.hdf5_path + " is no longer on the server");
    // 1 MiB, or less when the message limit is lower (a chunk carries ~20 bytes besides data).
    const std::size_t chunk = static_cast<std::size_t>(
        std::clamp<long long>(opt_.max_message_bytes - 1024, 4096, 1 << 20));
    std::vector<char> buf(chunk);
    v1::FieldsFileChunk c;
    long long offset = 0;
    do {
      if (ctx->IsCancelled()) return Status(StatusCode::CANCELLED, "the client went away");
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      const std::streamsize n = in.gcount();
      if (n <= 0 && offset < static_cast<long long>(size))
        return Status(StatusCode::DATA_LOSS, job + ": reading " + r.hdf5_path + " failed");
      c.set_data(buf.data(), static_cast<std::size_t>(std::max<std::streamsize>(n, 0)));
      c.set_offset(offset);
      c.set_total_bytes(static_cast<long long>(size));
      if (!writer->Write(c)) return Status(StatusCode::CANCELLED, "the client went away");
      offset += n;
    } while (offset < static_cast<long long>(size));
    return Status::OK;
  });
}

Status MesoshockService::ListMaterials(grpc::ServerContext* ctx, const v1::ListMaterialsRequest*,
                                       v1::ListMaterialsResponse* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("ListMaterials", [&]() -> Status {
    for (const auto& m : material_library()) *out->add_materials() = material_to_proto(m);
    return Status::OK;
  });
}

Status MesoshockService::Predict(grpc::ServerContext* ctx, const v1::PredictRequest* req,
                                 v1::PredictResponse* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("Predict", [&]() -> Status {
    const MaterialParams m = material_from_ref(req->material(), "material");
    const double phi = req->porosity();
    if (!std::isfinite(phi) || !(phi > 0 && phi < kPredictPorosityMax)) {
      // Open at 0: a dense solid has no pore to collapse (eq 13 divides by alpha0 - 1).
      return Status(StatusCode::INVALID_ARGUMENT,
                    "porosity must be in (0, " + format_number(kPredictPorosityMax) +
                        ") for a prediction (got " + format_number(phi) + ")");
    }
    const double u = req->velocity_km_s();
    if (u != 0) check_range(u, envelope::kVelocityMin, envelope::kVelocityMax, "velocity_km_s");
    Prediction p;
    try {
      p = predict(m, phi, u > 0 ? units::km_s_to_m_s(u) : std::numeric_limits<double>::quiet_NaN());
    } catch (const std::invalid_argument& e) {
      return Status(StatusCode::INVALID_ARGUMENT, e.what());  // e.g. a material without an EOS
    }
    out->set_porous_model(porous_model_name(p.porous_model));
    for (double v : {p.e_ds, p.e_dc, p.p_c1, p.p_c2, p.p_st, p.e_int}) {
      if (!std::isfinite(v)) {
        return Status(StatusCode::INVALID_ARGUMENT,
                      "material: the prediction is not finite for these parameters (porosity " +
                          format_number(phi) + ", velocity_km_s " + format_number(u) +
                          "); check material.params");
      }
    }
    out->set_e_ds_kj_kg(units::j_kg_to_kj_kg(p.e_ds));
    out->set_e_dc_kj_kg(units::j_kg_to_kj_kg(p.e_dc));
    out->set_p_c1_gpa(units::pa_to_gpa(p.p_c1));
    out->set_p_c2_gpa(units::pa_to_gpa(p.p_c2));
    if (p.has_velocity) {
      out->set_p_st_gpa(units::pa_to_gpa(p.p_st));
      out->set_rho_st_g_cc(units::kg_m3_to_g_cc(p.rho_st));
      out->set_e_int_kj_kg(units::j_kg_to_kj_kg(p.e_int));
      out->set_regime(regime_to_proto(p.regime));
    }
    return Status::OK;
  });
}

// ---------------------------------------------------------------------------------------------
// Studies: driven by the StudyManager, their runs ordinary jobs.

Status MesoshockService::SubmitStudy(grpc::ServerContext* ctx, const v1::SubmitStudyRequest* req,
                                     v1::Study* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("SubmitStudy", [&]() -> Status {
    if (shutting_down_ || !scheduler_.accepting() || !studies_) {
      return Status(StatusCode::UNAVAILABLE,
                    "the server is shutting down; submit again after restart");
    }
    const std::string peer = peer_host(ctx->peer());
    if (!limiter_.allow(peer)) {
      return Status(StatusCode::RESOURCE_EXHAUSTED,
                    "submission rate limit exceeded for " + peer + "; slow down and retry");
    }
    if (!req->has_spec()) {
      return Status(StatusCode::INVALID_ARGUMENT, "spec is required (SubmitStudyRequest.spec)");
    }
    const StudyRecord r = studies_->submit(req->spec());
    auto s = studies_->get(r.id);
    *out = wire_study(s ? *s : study_to_proto(r));
    return Status::OK;
  });
}

Status MesoshockService::GetStudy(grpc::ServerContext* ctx, const v1::GetStudyRequest* req,
                                  v1::Study* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("GetStudy", [&]() -> Status {
    if (!studies_) return Status(StatusCode::UNAVAILABLE, "studies are not served yet");
    auto s = studies_->get(req->id());
    if (!s) return Status(StatusCode::NOT_FOUND, "no study " + req->id());
    *out = wire_study(*s);
    return Status::OK;
  });
}

Status MesoshockService::ListStudies(grpc::ServerContext* ctx, const v1::ListStudiesRequest* req,
                                     v1::ListStudiesResponse* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("ListStudies", [&]() -> Status {
    if (req->page_size() < 0 || req->page_size() > 1000) {
      return Status(StatusCode::INVALID_ARGUMENT, "page_size must be in [0, 1000] (got " +
                                                      std::to_string(req->page_size()) + ")");
    }
    for (const auto& r : store_.list_studies(req->page_size() == 0 ? 50 : req->page_size()))
      *out->add_studies() = wire_study(study_to_proto(r));
    return Status::OK;
  });
}

Status MesoshockService::WatchStudy(grpc::ServerContext* ctx, const v1::WatchStudyRequest* req,
                                    grpc::ServerWriter<v1::Study>* writer) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("WatchStudy", [&]() -> Status {
    if (!studies_) return Status(StatusCode::UNAVAILABLE, "studies are not served yet");
    std::uint64_t seen = studies_->version(req->id());
    while (true) {
      auto s = studies_->get(req->id());
      if (!s) return Status(StatusCode::NOT_FOUND, "no study " + req->id());
      if (!writer->Write(wire_study(*s))) return Status::OK;  // the client went away
      if (s->state() != v1::STUDY_STATE_RUNNING) return Status::OK;
      do {
        if (ctx->IsCancelled()) return Status(StatusCode::CANCELLED, "watch cancelled");
        if (shutting_down_) {
          return Status(StatusCode::UNAVAILABLE,
                        "the server is shutting down; the study resumes after the restart");
        }
      } while (studies_->wait_change(req->id(), seen, opt_.watch_poll) == seen);
      seen = studies_->version(req->id());
    }
  });
}

Status MesoshockService::CancelStudy(grpc::ServerContext* ctx, const v1::CancelStudyRequest* req,
                                     v1::Study* out) {
  if (auto st = authorize(ctx); !st.ok()) return st;
  return guarded("CancelStudy", [&]() -> Status {
    if (!studies_) return Status(StatusCode::UNAVAILABLE, "studies are not served yet");
    auto s = studies_->cancel(req->id());
    if (!s) return Status(StatusCode::NOT_FOUND, "no study " + req->id());
    *out = wire_study(*s);
    return Status::OK;
  });
}

}  // namespace mesoshock::service

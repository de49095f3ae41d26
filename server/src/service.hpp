#pragma once
// The gRPC service mesoshock.v1.Mesoshock on the synchronous API. Every rpc checks the bearer
// token (when one is configured) in constant time; SubmitJob is rate-limited per client
// address; WatchJob replays the stored frames, then streams live progress and frames until the
// job ends, honouring client cancellation and server shutdown; GetParticleMap reads the last
// field snapshot of a succeeded job's HDF5 file.
#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <string>

#include "mesoshock/v1/mesoshock.grpc.pb.h"
#include "queue.hpp"
#include "store.hpp"
#include "study_manager.hpp"

namespace mesoshock::service {

// Token buckets keyed by client address: `rate` tokens per second, at most `burst` saved up.
class RateLimiter {
 public:
  RateLimiter(double rate, double burst) : rate_(rate), burst_(burst) {}
  // Takes one token for key; false when the bucket is empty. rate <= 0 disables the limit.
  bool allow(const std::string& key);
  bool allow(const std::string& key, std::chrono::steady_clock::time_point now);

 private:
  struct Bucket {
    double tokens;
    std::chrono::steady_clock::time_point last;
  };
  double rate_, burst_;
  std::mutex mu_;
  std::map<std::string, Bucket> buckets_;
};

// "ipv4:127.0.0.1:5432" -> "ipv4:127.0.0.1"; "ipv6:[::1]:5432" -> "ipv6:[::1]": the client
// address without the port, which changes per connection.
std::string peer_host(const std::string& peer);
// The credentials of an authorization header value with the Bearer scheme, the scheme matched
// case-insensitively ("bearer abc", "BEARER  abc" -> "abc"); empty for any other scheme.
std::string bearer_credentials(const std::string& authorization);
// Equal strings in time independent of where they differ.
bool constant_time_equal(const std::string& a, const std::string& b);

// The bytes of jobs a ListJobs page may carry: the server's max-message-bytes less room for
// the response's framing, so that no page is ever refused by the transport for its size.
size_t list_page_budget(long long max_message_bytes);
// Per job on the wire besides the job itself: its field tag and length prefix.
inline constexpr size_t kListEntryOverheadBytes = 8;

struct ServiceOptions {
  std::string token;  // empty: no authentication
  double submit_rate_per_s = 50;
  double submit_burst = 200;
  std::chrono::milliseconds watch_poll{200};      // how often a watcher checks cancel/shutdown
  long long max_message_bytes = 4 * 1024 * 1024;  // the server's send limit (maps, pages)
};

class MesoshockService final : public v1::Mesoshock::Service {
 public:
  MesoshockService(Store& store, Scheduler& scheduler, ServiceOptions options);

  // The studies' RPCs answer UNAVAILABLE until this is set.
  void set_studies(StudyManager* studies) { studies_ = studies; }

  // Ends the open watch streams (UNAVAILABLE) and refuses new submissions.
  void begin_shutdown() { shutting_down_ = true; }

  grpc::Status SubmitJob(grpc::ServerContext* ctx, const v1::SubmitJobRequest* req,
                         v1::Job* out) override;
  grpc::Status GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req,
                      v1::Job* out) override;
  grpc::Status ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* req,
                        v1::ListJobsResponse* out) override;
  grpc::Status CancelJob(grpc::ServerContext* ctx, const v1::CancelJobRequest* req,
                         v1::Job* out) override;
  grpc::Status WatchJob(grpc::ServerContext* ctx, const v1::WatchJobRequest* req,
                        grpc::ServerWriter<v1::WatchEvent>* writer) override;
  grpc::Status GetProfiles(grpc::ServerContext* ctx, const v1::GetProfilesRequest* req,
                           grpc::ServerWriter<v1::ProfileFrame>* writer) override;
  grpc::Status GetParticleMap(grpc::ServerContext* ctx, const v1::GetParticleMapRequest* req,
                              v1::ParticleMap* out) override;
  grpc::Status GetFieldsFile(grpc::ServerContext* ctx, const v1::GetFieldsFileRequest* req,
                             grpc::ServerWriter<v1::FieldsFileChunk>* writer) override;
  grpc::Status ListMaterials(grpc::ServerContext* ctx, const v1::ListMaterialsRequest* req,
                             v1::ListMaterialsResponse* out) override;
  grpc::Status Predict(grpc::ServerContext* ctx, const v1::PredictRequest* req,
                       v1::PredictResponse* out) override;
  // Studies (service_studies.cpp).
  grpc::Status SubmitStudy(grpc::ServerContext* ctx, const v1::SubmitStudyRequest* req,
                           v1::Study* out) override;
  grpc::Status GetStudy(grpc::ServerContext* ctx, const v1::GetStudyRequest* req,
                        v1::Study* out) override;
  grpc::Status ListStudies(grpc::ServerContext* ctx, const v1::ListStudiesRequest* req,
                           v1::ListStudiesResponse* out) override;
  grpc::Status WatchStudy(grpc::ServerContext* ctx, const v1::WatchStudyRequest* req,
                          grpc::ServerWriter<v1::Study>* writer) override;
  grpc::Status CancelStudy(grpc::ServerContext* ctx, const v1::CancelStudyRequest* req,
                           v1::Study* out) override;

 private:
  grpc::Status authorize(grpc::ServerContext* ctx) const;
  grpc::Status find(const std::string& id, JobRecord* out);

  Store& store_;
  Scheduler& scheduler_;
  ServiceOptions opt_;
  RateLimiter limiter_;
  std::atomic<bool> shutting_down_{false};
  StudyManager* studies_ = nullptr;
};

}  // namespace mesoshock::service

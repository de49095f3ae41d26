// The service at the edges of its API, as a process: listings larger than one message, long
// rows in `mesoshock list`, authorization schemes in any case, echoed input kept short,
// Predict's porosity and overflow, requests that do not parse, the CLI's exit code for a server
// out of resources, TLS set up wrong in each way a user can, and a data directory the server
// cannot write.
#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <future>
#include <nlohmann/json.hpp>
#include <set>

#include "server_process.hpp"
#include "spec.hpp"
#include "temp_dir.hpp"
#include "test_specs.hpp"

namespace mesoshock::test {
namespace {

using grpc::StatusCode;

class EdgesTest : public ::testing::Test {
 protected:
  TempDir dir;
  std::string err() const { return dir.file("cli.err"); }
  std::string log() const { return dir.file("server.log"); }

  std::unique_ptr<ServerProcess> start(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"--data-dir", dir.file("data"), "--stats-interval", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    return std::make_unique<ServerProcess>(args, log());
  }

  static grpc::Status submit(v1::Mesoshock::Stub& stub, const v1::JobSpec& spec,
                             const std::string& token = "") {
    v1::SubmitJobRequest req;
    *req.mutable_spec() = spec;
    v1::Job job;
    auto ctx = context(30, token);
    return stub.SubmitJob(ctx.get(), req, &job);
  }

  // The last lines of the CLI's stderr file (each call appends).
  std::string last_err() const {
    const std::string t = read_text(err());
    const auto at = t.rfind("mesoshock: ");
    return at == std::string::npos ? t : t.substr(at);
  }
};

// A unary call with hand-made request bytes (what a client that skips protobuf's own checks
// could send); returns the status.
grpc::Status raw_call(const std::shared_ptr<grpc::Channel>& ch, const std::string& method,
                      const std::string& bytes) {
  grpc::GenericStub stub(ch);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Slice slice(bytes);
  grpc::ByteBuffer req(&slice, 1), resp;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&ctx, method, grpc::StubOptions(), &req, &resp,
                 [&](grpc::Status s) { done.set_value(std::move(s)); });
  return done.get_future().get();
}

// grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo by hand (no reflection proto in
// the Debian packages): one request with field 7, list_services, set to ""; the raw bytes of the
// first response, which names each service.
std::string reflection_list_services(const std::shared_ptr<grpc::Channel>& ch) {
  grpc::GenericStub stub(ch);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::CompletionQueue cq;
  auto call =
      stub.PrepareCall(&ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* tag = nullptr;
  bool ok = false;
  auto step = [&] { return cq.Next(&tag, &ok) && ok; };
  call->StartCall(nullptr);
  std::string bytes;
  if (step()) {
    const std::string req("\x3a\x00", 2);
    grpc::Slice slice(req);
    grpc::ByteBuffer buf(&slice, 1), resp;
    call->Write(buf, nullptr);
    if (step()) {
      call->Read(&resp, nullptr);
      if (step()) {
        std::vector<grpc::Slice> slices;
        (void)resp.Dump(&slices);
        for (const auto& sl : slices)
          bytes.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
      }
    }
  }
  ctx.TryCancel();
  grpc::Status st;
  call->Finish(&st, nullptr);
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  return bytes;
}

TEST_F(EdgesTest, ReflectionAnswersWithoutATokenAndTheServiceDoesNot) {
  // The documented decision (docs/service.md, Security): the schema is public, the jobs are not.
  { std::ofstream(dir.file("token")) << "s3cret\n"; }
  auto server = start({"--token-file", dir.file("token"), "--paused"});
  EXPECT_NE(reflection_list_services(server->channel()).find("mesoshock.v1.Mesoshock"),
            std::string::npos);
  v1::ListJobsRequest req;
  v1::ListJobsResponse resp;
  auto ctx = context();
  EXPECT_EQ(server->stub()->ListJobs(ctx.get(), req, &resp).error_code(),
            StatusCode::UNAUTHENTICATED);
}

TEST_F(EdgesTest, ListingsLargerThanAMessageArePagedByBytesAndPrintOneLineAJob) {
  auto server = start({"--paused", "--rate-limit", "0"});
  auto stub = server->stub();
  // 450 jobs with the largest labels a spec may carry: 32 keys of 64 characters, values of
  // 256. Each job is about 10.6 kB, all of them 4.8 MB: more than the 4 MiB message limit.
  constexpr int kJobs = 450;
  for (int i = 0; i < kJobs; ++i) {
    v1::JobSpec s = tiny_powder(static_cast<std::uint64_t>(i + 1));
    for (int k = 0; k < 32; ++k) {
      std::string key = std::to_string(k);
      key.resize(64, 'x');
      (*s.mutable_labels())[key] = std::string(256, static_cast<char>('a' + k % 26));
    }
    ASSERT_TRUE(submit(*stub, s).ok()) << i;
  }
  std::set<std::string> seen;
  int pages = 0;
  v1::ListJobsRequest req;
  req.set_page_size(1000);
  for (;;) {
    v1::ListJobsResponse resp;
    auto ctx = context();
    const grpc::Status st = stub->ListJobs(ctx.get(), req, &resp);
    ASSERT_TRUE(st.ok()) << st.error_message();
    ++pages;
    // Every page stays within the default 4 MiB max-message-bytes.
    EXPECT_LE(resp.ByteSizeLong(), 4u * 1024 * 1024);
    for (const auto& j : resp.jobs()) EXPECT_TRUE(seen.insert(j.id()).second) << j.id();
    if (resp.next_page_token().empty()) break;
    req.set_page_token(resp.next_page_token());
  }
  EXPECT_EQ(seen.size(), static_cast<size_t>(kJobs));  // every job once, none lost at a seam
  EXPECT_EQ(pages, 2);                                 // 4.8 MB in pages of under 4 MiB

  // The CLI pages through too, and prints each job on a line of its own: the header plus one
  // line per job, each line holding the job's 32 labels whole (32 x 321 characters and more).
  const CliRun list = cli("list --server " + server->address() + " --limit 1000", err());
  ASSERT_EQ(list.code, 0) << last_err();
  EXPECT_EQ(std::count(list.out.begin(), list.out.end(), '\n'), kJobs + 1);
  const auto second = list.out.find('\n') + 1;
  const std::string row = list.out.substr(second, list.out.find('\n', second) - second);
  EXPECT_EQ(row.rfind("j-", 0), 0u) << row.substr(0, 80);
  EXPECT_GT(row.size(), 32u * 321);
}

TEST_F(EdgesTest, TheBearerSchemeIsMatchedInAnyCase) {
  { std::ofstream(dir.file("token")) << "s3cret\n"; }
  auto server = start({"--token-file", dir.file("token"), "--paused"});
  auto stub = server->stub();
  for (const char* scheme : {"Bearer", "bearer", "BEARER"}) {
    grpc::ClientContext ctx;
    ctx.AddMetadata("authorization", std::string(scheme) + " s3cret");
    v1::ListJobsRequest req;
    v1::ListJobsResponse resp;
    const grpc::Status st = stub->ListJobs(&ctx, req, &resp);
    EXPECT_TRUE(st.ok()) << scheme << ": " << st.error_message();
  }
  grpc::ClientContext ctx;
  ctx.AddMetadata("authorization", "Basic s3cret");  // another scheme is not a bearer token
  v1::ListJobsRequest req;
  v1::ListJobsResponse resp;
  EXPECT_EQ(stub->ListJobs(&ctx, req, &resp).error_code(), StatusCode::UNAUTHENTICATED);
}

TEST_F(EdgesTest, EchoedInputIsCutSoTheFieldsErrorArrives) {
  auto server = start({"--paused"});
  auto stub = server->stub();
  v1::GetJobRequest req;
  req.set_id(std::string(9000, 'j'));  // a 9 kB id: whole, its echo would pass 8 kB of metadata
  v1::Job job;
  auto ctx = context();
  const grpc::Status st = stub->GetJob(ctx.get(), req, &job);
  EXPECT_EQ(st.error_code(), StatusCode::NOT_FOUND);
  EXPECT_EQ(st.error_message(), "job '" + std::string(64, 'j') + "...' (9000 bytes) not found");

  v1::JobSpec s = tiny_powder();
  s.mutable_material()->set_name(std::string(1 << 20, 'm'));  // a 1 MB material name
  const grpc::Status big = submit(*stub, s);
  EXPECT_EQ(big.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(big.error_message().find("(1048576 bytes) is not a library material"),
            std::string::npos)
      << big.error_message().substr(0, 200);
}

TEST_F(EdgesTest, PredictRefusesPorosityZeroAndOverflowingMaterialsByName) {
  auto server = start({"--paused"});
  auto stub = server->stub();
  auto predict = [&](const v1::PredictRequest& req) {
    v1::PredictResponse resp;
    auto ctx = context();
    return stub->Predict(ctx.get(), req, &resp);
  };
  v1::PredictRequest req;
  req.mutable_material()->set_name("ni-alloy-1");
  req.set_velocity_km_s(0.75);
  const grpc::Status zero = predict(req);  // porosity 0: a dense solid, nothing to predict
  EXPECT_EQ(zero.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(zero.error_message(), "porosity must be in (0, 0.95) for a prediction (got 0)");
  req.set_porosity(0.4);
  EXPECT_TRUE(predict(req).ok());
  *req.mutable_material()->mutable_params() =
      service::material_to_proto(*find_material("ni-alloy-1"));
  req.mutable_material()->mutable_params()->set_rho0_g_cc(1e300);  // p_st would be inf
  const grpc::Status huge = predict(req);
  EXPECT_EQ(huge.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(huge.error_message(),
            "material.params: material.rho0_g_cc must be at most 100 in magnitude (got 1e+300)");
}

TEST_F(EdgesTest, ARequestThatDoesNotParseIsAnsweredWithWords) {
  auto server = start({"--paused"});
  // A SubmitJobRequest whose label value is the byte 0xff: protobuf refuses to parse it.
  v1::SubmitJobRequest req;
  *req.mutable_spec() = tiny_powder();
  (*req.mutable_spec()->mutable_labels())["run"] = "\xff";
  std::string bytes;
  req.SerializePartialToString(&bytes);
  const grpc::Status st = raw_call(server->channel(), "/mesoshock.v1.Mesoshock/SubmitJob", bytes);
  EXPECT_EQ(st.error_code(), StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("must be valid UTF-8"), std::string::npos)
      << st.error_message();
  // The CLI names the field before sending.
  const CliRun bad = cli("submit --server " + server->address() +
                             " --material ni-alloy-1 --porosity 0.4 --d-min 1 --velocity 0.5 "
                             "--label run=$(printf '\\377')",
                         err());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(last_err().find("spec.labels['run'].value must be valid UTF-8 text"), std::string::npos)
      << last_err();
}

TEST_F(EdgesTest, TheCliGivesAServerOutOfResourcesItsOwnExitCode) {
  auto server = start({"--paused", "--max-queued", "1"});
  const std::string sub = "submit --server " + server->address() +
                          " --material ni-alloy-1 --porosity 0.4 --d-min 1 --velocity 0.5";
  ASSERT_EQ(cli(sub + " --seed 1", err()).code, 0) << last_err();
  const CliRun full = cli(sub + " --seed 2", err());  // the queue bound of 1 is reached
  EXPECT_EQ(full.code, 4);
  EXPECT_NE(last_err().find("the server is out of a resource and refused ("), std::string::npos)
      << last_err();
  EXPECT_NE(last_err().find("queue is full"), std::string::npos) << last_err();
}

// Certificates made with the openssl command: self-signed, each its own CA.
class TlsEdgesTest : public EdgesTest {
 protected:
  void SetUp() override {
    if (std::system("command -v openssl >/dev/null 2>&1") != 0) GTEST_SKIP() << "no openssl";
  }
  std::string make_cert(const std::string& name, const std::string& san) {
    const std::string cmd =
        "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 "
        "-nodes -days 2 -subj /CN=mesoshock-test -addext subjectAltName=" +
        san + " -keyout " + dir.file(name + ".key") + " -out " + dir.file(name + ".crt") + " 2>>" +
        dir.file("openssl.err");
    EXPECT_EQ(std::system(cmd.c_str()), 0) << read_text(dir.file("openssl.err"));
    return dir.file(name);
  }
  std::unique_ptr<ServerProcess> start_tls(const std::string& cert) {
    return start({"--paused", "--tls-cert", cert + ".crt", "--tls-key", cert + ".key"});
  }
};

TEST_F(TlsEdgesTest, EachWayOfGettingTlsWrongIsNamed) {
  const std::string good = make_cert("good", "IP:127.0.0.1");
  const std::string other = make_cert("other", "IP:127.0.0.1");
  const std::string misnamed = make_cert("misnamed", "DNS:elsewhere.example");
  {
    auto server = start_tls(good);
    const std::string s = " --server " + server->address();
    // Right: the CA that signed it.
    EXPECT_EQ(cli("list" + s + " --tls-ca " + good + ".crt", err()).code, 0) << last_err();
    const CliRun plain = cli("list" + s, err());
    EXPECT_EQ(plain.code, 3);
    EXPECT_NE(last_err().find("speaks TLS and this client connected without it: pass --tls-ca"),
              std::string::npos)
        << last_err();
    const CliRun wrong_ca = cli("list" + s + " --tls-ca " + other + ".crt", err());
    EXPECT_EQ(wrong_ca.code, 3);
    EXPECT_NE(last_err().find("presented a certificate that the CA in --tls-ca does not vouch for"),
              std::string::npos)
        << last_err();
    { std::ofstream(dir.file("garbage.pem")) << "not a certificate\n"; }
    const CliRun garbage = cli("list" + s + " --tls-ca " + dir.file("garbage.pem"), err());
    EXPECT_EQ(garbage.code, 2);
    EXPECT_NE(last_err().find("holds no PEM certificate"), std::string::npos) << last_err();
    const CliRun missing = cli("list" + s + " --tls-ca " + dir.file("missing.pem"), err());
    EXPECT_EQ(missing.code, 2);
    EXPECT_NE(last_err().find("cannot read TLS CA file " + dir.file("missing.pem") +
                              " (No such file or directory)"),
              std::string::npos)
        << last_err();
  }
  {
    auto server = start_tls(misnamed);
    const CliRun name =
        cli("list --server " + server->address() + " --tls-ca " + misnamed + ".crt", err());
    EXPECT_EQ(name.code, 3);
    EXPECT_NE(last_err().find("presented a certificate that does not name the host connected to"),
              std::string::npos)
        << last_err();
  }
  {
    auto server = start({"--paused"});  // plaintext
    const CliRun tls_to_plain =
        cli("list --server " + server->address() + " --tls-ca " + good + ".crt", err());
    EXPECT_EQ(tls_to_plain.code, 3);
    EXPECT_NE(last_err().find("the server does not seem to speak TLS; drop --tls-ca"),
              std::string::npos)
        << last_err();
  }
  // Nothing listening at all keeps its own message.
  const CliRun none = cli("list --server 127.0.0.1:1", err());
  EXPECT_EQ(none.code, 3);
  EXPECT_NE(last_err().find("cannot reach a mesoshock server at 127.0.0.1:1 (Connection refused)"),
            std::string::npos)
      << last_err();
}

TEST_F(EdgesTest, AListenNameThatOnlyLooksLikeLoopbackIsRefused) {
  ServerProcess server({"--listen", "127.example.invalid:50641", "--data-dir", dir.file("data")},
                       log(), false);
  EXPECT_EQ(server.wait(), 2);
  EXPECT_NE(read_text(log()).find("refusing to listen on non-loopback address "
                                  "127.example.invalid:50641 (the host 127.example.invalid does "
                                  "not resolve"),
            std::string::npos)
      << read_text(log());
}

TEST_F(EdgesTest, AReadOnlyDataDirectoryIsNamed) {
  // Permissions bind only an unprivileged user: as root the server runs as nobody.
  const std::string data = dir.file("ro");
  ASSERT_EQ(mkdir(data.c_str(), 0555), 0);
  ASSERT_EQ(chmod(dir.path().c_str(), 0755), 0);
  std::string prefix;
  if (geteuid() == 0) {
    if (std::system("command -v setpriv >/dev/null 2>&1") != 0) GTEST_SKIP() << "no setpriv";
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
  }
  const std::string cmd = prefix + kServerBinary + " --listen 127.0.0.1:0 --data-dir " + data +
                          " 2>" + dir.file("ro.err");
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << read_text(dir.file("ro.err"));
  EXPECT_NE(read_text(dir.file("ro.err"))
                .find("the data directory " + data + " is not writable (Permission denied)"),
            std::string::npos)
      << read_text(dir.file("ro.err"));
  // A writable data directory with the database in the read-only one: SQLite's "unable to open
  // database file" comes with the reason.
  const std::string rw = dir.file("rw");
  ASSERT_EQ(mkdir(rw.c_str(), 0777), 0);
  ASSERT_EQ(chmod(rw.c_str(), 0777), 0);  // past the umask
  const int db_status = std::system((prefix + kServerBinary + " --listen 127.0.0.1:0 --data-dir " +
                                     rw + " --db " + data + "/jobs.db 2>" + dir.file("db.err"))
                                        .c_str());
  ASSERT_TRUE(WIFEXITED(db_status));
  EXPECT_EQ(WEXITSTATUS(db_status), 2) << read_text(dir.file("db.err"));
  EXPECT_NE(read_text(dir.file("db.err")).find("cannot open the database " + data + "/jobs.db: "),
            std::string::npos)
      << read_text(dir.file("db.err"));
  EXPECT_NE(read_text(dir.file("db.err"))
                .find("; its directory " + data + " is not writable (Permission denied)"),
            std::string::npos)
      << read_text(dir.file("db.err"));
}

}  // namespace
}  // namespace mesoshock::test

// mesoshock fields: a remote job's HDF5 fields file, fetched over the API.
//   mesoshock fields ID --out FILE.h5 [--server ADDR] [-o table|json]
// The server streams the file in chunks (GetFieldsFile); they are written to FILE.h5.tmp,
// checked (contiguous offsets, the total the server announced) and renamed to FILE.h5 only when
// whole, so an interrupted transfer never leaves a truncated file under the name. The XDMF
// index is written beside it, naming FILE.h5, for ParaView.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "mesoshock/output.hpp"
#include "remote/command_support.hpp"
#include "remote/connection.hpp"

namespace mesoshock::cli {
namespace {

using namespace remote;
namespace fs = std::filesystem;

struct FieldsOptions {
  std::string id, out, output = "table";
  ConnectionFlags conn;
};

int fields_command(const FieldsOptions& o) {
  const std::string path = o.out.empty() ? o.id + ".h5" : o.out;
  if (fs::path(path).extension() == ".xdmf") {
    std::cerr << "mesoshock: --out must not end in .xdmf (the index is written beside it)\n";
    return kExitBadInput;
  }
  auto conn = connect(o.conn);
  v1::GetFieldsFileRequest req;
  req.set_id(o.id);
  auto ctx = conn->context(3600);
  auto reader = conn->stub().GetFieldsFile(ctx.get(), req);
  const std::string tmp = path + ".tmp";
  long long received = 0, total = -1;
  bool ok = true;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::cerr << "mesoshock: cannot write " << tmp << "\n";
      return kExitBadInput;
    }
    v1::FieldsFileChunk c;
    while (reader->Read(&c)) {
      if (c.offset() != received || (total >= 0 && c.total_bytes() != total)) ok = false;
      total = c.total_bytes();
      out.write(c.data().data(), static_cast<std::streamsize>(c.data().size()));
      received += static_cast<long long>(c.data().size());
    }
    out.flush();
    if (!out) ok = false;
  }
  const grpc::Status st = reader->Finish();
  if (!st.ok() || !ok || received != total) {
    std::error_code ec;
    fs::remove(tmp, ec);
    conn->check(st, "fields file of " + o.id);  // throws with the exit code of the status
    std::cerr << "mesoshock: the fields file of " << o.id << " came incomplete (" << received
              << " of " << total << " bytes); nothing written\n";
    return kExitJobFailed;
  }
  fs::rename(tmp, path);
  write_xdmf_index(path);

  if (o.output == "json") {
    std::cout << nlohmann::ordered_json{{"id", o.id},
                                        {"path", path},
                                        {"xdmf", fs::path(path).replace_extension(".xdmf")},
                                        {"bytes", received}}
                     .dump()
              << "\n";
  } else {
    std::cout << path << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_fields_command(CLI::App& app, CliContext& ctx) {
  auto o = std::make_shared<FieldsOptions>();
  auto* sub = app.add_subcommand(
      "fields", "fetch a remote job's HDF5 fields file (streamed) and write the .xdmf beside it");
  sub->add_option("id", o->id, "job id")->required();
  sub->add_option("--out", o->out, "the HDF5 file to write (default ./ID.h5)");
  sub->add_option("-o,--output", o->output, "output format: table (default; the path) or json")
      ->check(CLI::IsMember({"table", "json"}));
  add_connection_flags(sub, o->conn);
  sub->callback([o, &ctx] { run_guarded(ctx, [&] { return fields_command(*o); }); });
}

}  // namespace mesoshock::cli

// The run directory of a job run outside the server. See job_files.hpp.
#include "job_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace mesoshock::service {

namespace fs = std::filesystem;

std::string JobFiles::run_dir() const {
  return (fs::path(jobs_dir) / (id + ".run")).string();
}
std::string JobFiles::spec() const {
  return (fs::path(run_dir()) / "spec.json").string();
}
std::string JobFiles::events(int run) const {
  return (fs::path(run_dir()) / ("events." + std::to_string(run) + ".bin")).string();
}
std::string JobFiles::result() const {
  return (fs::path(run_dir()) / "result.pb").string();
}
std::string JobFiles::error() const {
  return (fs::path(run_dir()) / "error.txt").string();
}
std::string JobFiles::fields() const {
  return (fs::path(jobs_dir) / (id + ".h5")).string();
}
std::string JobFiles::slurm_output() const {
  return (fs::path(run_dir()) / "slurm-%j.out").string();
}

JobFiles job_files_of_run_dir(const std::string& run_dir) {
  fs::path p = fs::absolute(fs::path(run_dir)).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  const std::string suffix = ".run";
  if (name.size() <= suffix.size() ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    throw std::invalid_argument("the run directory must be named <job id>.run (got " + p.string() +
                                ")");
  }
  return JobFiles{p.parent_path().string(), name.substr(0, name.size() - suffix.size())};
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "cannot create " + tmp);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::system_error(err, std::generic_category(), "cannot write " + tmp);
    }
    done += static_cast<size_t>(n);
  }
  // On disk before it is renamed into view: a reader on another node sees all of it or none.
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::system_error(err, std::generic_category(), "cannot write " + tmp);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::system_error(err, std::generic_category(), "cannot rename " + tmp);
  }
}

std::optional<std::string> read_whole_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int latest_events_run(const JobFiles& files) {
  int best = -1;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(files.run_dir(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("events.", 0) != 0 || name.size() < 12 ||
        name.compare(name.size() - 4, 4, ".bin") != 0) {
      continue;
    }
    try {
      size_t used = 0;
      const std::string digits = name.substr(7, name.size() - 11);
      const int n = std::stoi(digits, &used);
      if (used == digits.size() && n > best) best = n;
    } catch (const std::exception&) {
    }
  }
  return best;
}

EventWriter::EventWriter(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw std::system_error(errno, std::generic_category(), "cannot create " + path);
}

EventWriter::~EventWriter() {
  if (f_) std::fclose(f_);
}

void EventWriter::write(const v1::WatchEvent& event) {
  std::string bytes;
  event.SerializeToString(&bytes);
  const auto n = static_cast<std::uint32_t>(bytes.size());
  const unsigned char len[4] = {static_cast<unsigned char>(n), static_cast<unsigned char>(n >> 8),
                                static_cast<unsigned char>(n >> 16),
                                static_cast<unsigned char>(n >> 24)};
  if (std::fwrite(len, 1, 4, f_) != 4 || std::fwrite(bytes.data(), 1, bytes.size(), f_) != n ||
      std::fflush(f_) != 0) {
    throw std::system_error(errno, std::generic_category(), "cannot append to " + path_);
  }
}

std::vector<v1::WatchEvent> EventTailer::read_new() {
  std::vector<v1::WatchEvent> out;
  std::ifstream in(path_, std::ios::binary);
  if (!in) return out;
  in.seekg(offset_);
  for (;;) {
    unsigned char len[4];
    if (!in.read(reinterpret_cast<char*>(len), 4)) break;
    const std::uint32_t n =
        static_cast<std::uint32_t>(len[0]) | (static_cast<std::uint32_t>(len[1]) << 8) |
        (static_cast<std::uint32_t>(len[2]) << 16) | (static_cast<std::uint32_t>(len[3]) << 24);
    std::string bytes(n, '\0');
    if (!in.read(bytes.data(), n)) break;  // a record being written: taken next time
    v1::WatchEvent ev;
    if (!ev.ParseFromString(bytes)) break;
    offset_ += 4 + static_cast<std::int64_t>(n);
    out.push_back(std::move(ev));
  }
  return out;
}

}  // namespace mesoshock::service

#pragma once
// Structured logs: one line per event on stderr, logfmt style
//   ts=2026-01-02T03:04:05.678Z level=info event=job_state job=j-1a2b state=running
// Values with spaces, quotes or '=' are quoted. Thread-safe.
#include <chrono>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace mesoshock::service {

// UTC time as ISO-8601 with milliseconds ("2026-01-02T03:04:05.678Z"), sortable as text.
std::string iso_time(std::chrono::system_clock::time_point t);
inline std::string now_iso() {
  return iso_time(std::chrono::system_clock::now());
}

using LogField = std::pair<std::string_view, std::string>;
void log_event(std::string_view level, std::string_view event,
               std::initializer_list<LogField> fields = {});
inline void log_info(std::string_view event, std::initializer_list<LogField> fields = {}) {
  log_event("info", event, fields);
}
inline void log_warn(std::string_view event, std::initializer_list<LogField> fields = {}) {
  log_event("warn", event, fields);
}
inline void log_error(std::string_view event, std::initializer_list<LogField> fields = {}) {
  log_event("error", event, fields);
}
// Silences log_event (tests of the library).
void set_log_enabled(bool enabled);

}  // namespace mesoshock::service

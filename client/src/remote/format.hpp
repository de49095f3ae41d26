#pragma once
// Rendering of jobs, results, progress and profiles for the remote commands: aligned tables for
// people, the protobuf JSON mapping (snake_case) for programs, CSV for profiles.
#include <ostream>
#include <string>
#include <vector>

#include "mesoshock/v1/mesoshock.pb.h"

namespace mesoshock::cli::remote {

std::string to_json(const google::protobuf::Message& m, bool pretty = true);
// "queued", "running", ... as the server's database spells them.
std::string state_text(v1::JobState s);
std::string regime_text(v1::Regime r);
std::string format_number(double v, int digits = 4);
std::string format_duration(double seconds);  // "42 s", "3 min 20 s", "1 h 05 min"

void print_job_table(std::ostream& out, const v1::Job& job);
void print_job_list(std::ostream& out, const std::vector<v1::Job>& jobs);
void print_result_table(std::ostream& out, const v1::JobResult& r);
// A powder run's classifier ratio, its margin from the nearest threshold and the plain word;
// near the threshold, that the majority over packings is the answer that reproduces the paper.
// Numbers right-aligned in value_width columns after the 22-column key, as the table around it.
void print_regime_certainty(std::ostream& out, const v1::JobResult& r, int value_width = 14);

// The densification front of a frame: in a powder bed the top of the compacted layer (the
// porosity below half the bed's); in a solid the highest point where the density has risen past
// halfway to its peak. 0 when nothing is compacted yet.
double densification_front_um(const v1::ProfileFrame& f);
// "frame t=0.12 us: front y=8.4 um, peak E_tkin 12 E_int 30 E_mkin 4.1 kJ/kg"
std::string frame_summary(const v1::ProfileFrame& f);
// One line of progress: "42.0%  t=0.123 us  steps 1200  3.10e+06 cells/s  ETA 12 s".
std::string progress_line(const v1::Progress& p);
// The same behind a bar, for a terminal: "[########............] 42.0% ...".
std::string progress_bar(const v1::Progress& p, int width = 24);

// CSV with one row per (frame, point): frame,time_us,y_um,e_tkin_kj_kg,... (the ProfileFrame
// fields in order).
void write_profiles_csv(std::ostream& out, const std::vector<v1::ProfileFrame>& frames);
// {"frames": [ProfileFrame JSON, ...]}
void write_profiles_json(std::ostream& out, const std::vector<v1::ProfileFrame>& frames);

}  // namespace mesoshock::cli::remote

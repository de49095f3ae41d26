// Chart from JSON (figures.hpp documents the keys): what scripts hand `mesoshock plot --chart`.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "mesoshock/figures.hpp"

namespace mesoshock {
namespace {

using nlohmann::json;

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument("chart: " + where + " must be " + what);
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) bad(where, "a number");
  return j.get<double>();
}

std::uint32_t colour(const json& j, const std::string& where) {
  const std::string s = j.is_string() ? j.get<std::string>() : "";
  if (s.size() != 7 || s[0] != '#' ||
      s.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos)
    bad(where, "a colour \"#rrggbb\"");
  return static_cast<std::uint32_t>(std::strtoul(s.c_str() + 1, nullptr, 16));
}

char marker(const json& j, const std::string& where) {
  const std::string s = j.is_string() ? j.get<std::string>() : "?";
  if (s.empty()) return 0;
  if (s.size() != 1 || std::string("os^d").find(s[0]) == std::string::npos)
    bad(where, "one of \"\", \"o\", \"s\", \"^\", \"d\"");
  return s[0];
}

std::vector<double> numbers(const json& j, const std::string& where) {
  if (!j.is_array()) bad(where, "an array of numbers");
  std::vector<double> v;
  for (std::size_t k = 0; k < j.size(); ++k)
    v.push_back(number(j[k], where + "[" + std::to_string(k) + "]"));
  return v;
}

std::string text(const json& j, const std::string& where) {
  if (!j.is_string()) bad(where, "a string");
  return j.get<std::string>();
}

bool flag(const json& j, const std::string& where) {
  if (!j.is_boolean()) bad(where, "true or false");
  return j.get<bool>();
}

const json* get(const json& obj, const char* key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

}  // namespace

Chart chart_from_json(const json& j) {
  if (!j.is_object()) bad("the chart", "a JSON object");
  Chart ch;
  if (auto* v = get(j, "title")) ch.title = text(*v, "title");
  if (auto* v = get(j, "x_label")) ch.x_label = text(*v, "x_label");
  if (auto* v = get(j, "y_label")) ch.y_label = text(*v, "y_label");
  if (auto* v = get(j, "x_log")) ch.x_log = flag(*v, "x_log");
  if (auto* v = get(j, "y_log")) ch.y_log = flag(*v, "y_log");
  if (auto* v = get(j, "y_from_zero")) ch.y_from_zero = flag(*v, "y_from_zero");
  if (auto* v = get(j, "x_min")) ch.x_min = number(*v, "x_min");
  if (auto* v = get(j, "x_max")) ch.x_max = number(*v, "x_max");
  if (auto* v = get(j, "y_min")) ch.y_min = number(*v, "y_min");
  if (auto* v = get(j, "y_max")) ch.y_max = number(*v, "y_max");
  if (auto* v = get(j, "notes")) {
    if (!v->is_array()) bad("notes", "an array of strings");
    for (std::size_t k = 0; k < v->size(); ++k)
      ch.notes.push_back(text((*v)[k], "notes[" + std::to_string(k) + "]"));
  }
  if (auto* v = get(j, "curves")) {
    if (!v->is_array()) bad("curves", "an array");
    for (std::size_t k = 0; k < v->size(); ++k) {
      const json& c = (*v)[k];
      const std::string at = "curves[" + std::to_string(k) + "]";
      if (!c.is_object()) bad(at, "an object");
      ChartCurve cv;
      if (auto* f = get(c, "label")) cv.label = text(*f, at + ".label");
      if (auto* f = get(c, "colour")) cv.colour = colour(*f, at + ".colour");
      if (auto* f = get(c, "x")) cv.x = numbers(*f, at + ".x");
      if (auto* f = get(c, "y")) cv.y = numbers(*f, at + ".y");
      if (cv.x.size() != cv.y.size()) bad(at + ".x and .y", "of the same length");
      if (auto* f = get(c, "dashed")) cv.dashed = flag(*f, at + ".dashed");
      if (auto* f = get(c, "width")) cv.width = number(*f, at + ".width");
      if (!(cv.width > 0 && cv.width <= 20)) bad(at + ".width", "in (0, 20] px");
      if (auto* f = get(c, "marker")) cv.marker = marker(*f, at + ".marker");
      ch.curves.push_back(std::move(cv));
    }
  }
  if (auto* v = get(j, "points")) {
    if (!v->is_array()) bad("points", "an array");
    for (std::size_t k = 0; k < v->size(); ++k) {
      const json& c = (*v)[k];
      const std::string at = "points[" + std::to_string(k) + "]";
      if (!c.is_object()) bad(at, "an object");
      ChartPoint p;
      p.x = number(c.value("x", json()), at + ".x");
      p.y = number(c.value("y", json()), at + ".y");
      if (auto* f = get(c, "text")) p.text = text(*f, at + ".text");
      if (auto* f = get(c, "colour")) p.colour = colour(*f, at + ".colour");
      if (auto* f = get(c, "marker")) p.marker = marker(*f, at + ".marker");
      if (auto* f = get(c, "legend")) p.legend = text(*f, at + ".legend");
      if (auto* f = get(c, "x_lo")) p.x_lo = number(*f, at + ".x_lo");
      if (auto* f = get(c, "x_hi")) p.x_hi = number(*f, at + ".x_hi");
      if (auto* f = get(c, "y_lo")) p.y_lo = number(*f, at + ".y_lo");
      if (auto* f = get(c, "y_hi")) p.y_hi = number(*f, at + ".y_hi");
      ch.points.push_back(std::move(p));
    }
  }
  if (auto* v = get(j, "vlines")) {
    if (!v->is_array()) bad("vlines", "an array");
    for (std::size_t k = 0; k < v->size(); ++k) {
      const json& c = (*v)[k];
      const std::string at = "vlines[" + std::to_string(k) + "]";
      if (!c.is_object()) bad(at, "an object");
      ChartVLine l;
      l.x = number(c.value("x", json()), at + ".x");
      if (auto* f = get(c, "text")) l.text = text(*f, at + ".text");
      if (auto* f = get(c, "colour")) l.colour = colour(*f, at + ".colour");
      if (auto* f = get(c, "dashed")) l.dashed = flag(*f, at + ".dashed");
      ch.vlines.push_back(std::move(l));
    }
  }
  return ch;
}

}  // namespace mesoshock

#pragma once
// Small text helpers shared by the apps' progress lines and error messages (header only).
#include <cmath>
#include <cstdio>
#include <exception>
#include <iomanip>
#include <sstream>
#include <string>

namespace apps_text {

/// A number with `digits` significant digits.
inline std::string num(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

/// Seconds as h:mm:ss ("--:--:--" when unknown).
inline std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = std::lround(s);
  char b[32];
  std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

/// The text of a deal.II exception without its file/line banner and stack trace, on one line.
inline std::string deal_message(const std::exception& e) {
  std::string s = e.what();
  const std::string key = "Additional information:";
  if (const auto k = s.find(key); k != std::string::npos) s = s.substr(k + key.size());
  if (const auto end = s.find("\nStacktrace"); end != std::string::npos) s = s.substr(0, end);
  std::string out;
  bool space = false;
  for (char c : s) {
    if (c == '\n' || c == ' ' || c == '\t') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  while (!out.empty() && (out.back() == '-' || out.back() == ' ')) out.pop_back();
  return out;
}

}  // namespace apps_text

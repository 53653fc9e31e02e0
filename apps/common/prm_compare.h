#pragma once
// Resuming with changed parameters: the PRM texts (deal.II ParameterHandler, PRM format) of a
// checkpoint and of the resuming run are compared entry by entry ("Section/Subsection/Entry" ->
// value). Entries that cannot change a run's physics may differ: everything under Output/
// (intervals, plots, checkpoint cadence) and Time/Maximum wall overlap (a guard: a run that
// passes it is unchanged by it). Any other difference, or an entry present on one side only,
// is a physics difference and resuming is refused.
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dem/types.h"

namespace apps_prm {

inline std::map<std::string, std::string> entries(const std::string& text) {
  std::map<std::string, std::string> out;
  std::vector<std::string> path;
  std::istringstream in(text);
  std::string line;
  auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  while (std::getline(in, line)) {
    line = trim(line.substr(0, line.find('#')));
    if (line.rfind("subsection ", 0) == 0) {
      path.push_back(trim(line.substr(11)));
    } else if (line == "end") {
      if (!path.empty()) path.pop_back();
    } else if (line.rfind("set ", 0) == 0) {
      const auto eq = line.find('=');
      if (eq == std::string::npos) continue;
      std::string key;
      for (const auto& p : path) key += p + "/";
      out[key + trim(line.substr(4, eq - 4))] = trim(line.substr(eq + 1));
    }
  }
  return out;
}

/// Whether an entry may differ between a checkpoint and the run that resumes it.
inline bool may_change_on_resume(const std::string& key) {
  return key.rfind("Output/", 0) == 0 || key == "Time/Maximum wall overlap";
}

/// The entries that differ, as "key: 'old' -> 'new'" lines, split into those that may change
/// on resume (`allowed`) and the others (`refused`).
struct Differences {
  std::vector<std::string> allowed, refused;
};
inline Differences differences(const std::string& old_text, const std::string& new_text) {
  const auto a = entries(old_text), b = entries(new_text);
  Differences d;
  auto add = [&](const std::string& key, const std::string& va, const std::string& vb) {
    const std::string line = key + ": '" + va + "' -> '" + vb + "'";
    (may_change_on_resume(key) ? d.allowed : d.refused).push_back(line);
  };
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) add(k, v, "(absent)");
    else if (it->second != v) add(k, v, it->second);
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) add(k, "(absent)", v);
  return d;
}

/// --resume: refuses (dem::Error listing the entries) when a physics entry of `stored` (the
/// checkpoint's parameter text) differs from `current`; `where` names the checkpoint in the
/// message. Prints the entries that may change and did, each after `tag`. Returns whether the
/// texts differ at all (the caller then rewrites parameters.prm).
inline bool check_resume_parameters(const std::string& stored, const std::string& current,
                                    const std::string& where, const std::string& tag) {
  if (stored == current) return false;
  const Differences d = differences(stored, current);
  if (!d.refused.empty()) {
    std::string list;
    for (const auto& l : d.refused) list += "\n  " + l;
    throw dem::Error("--resume: the parameters differ from those of " + where + ":" + list +
                     "\nresume with the same preset, file and --set options (only Output/ "
                     "entries and Time/Maximum wall overlap may change)");
  }
  for (const auto& l : d.allowed)
    std::cout << tag << "resuming with a changed entry (not physics): " << l << std::endl;
  return true;
}

}  // namespace apps_prm

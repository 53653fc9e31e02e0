#pragma once
// Running an app's plot script on its results (header only): /usr/bin/python3 <script> <folder>.
// A missing script or a failing one is reported, never fatal: the CSV files are the results.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace apps_plot {

/// tag: the app's progress prefix ("[drag_study]"); complete: what the warning says is written
/// regardless ("the CSV files are complete").
inline void run_script(const std::string& tag, const std::string& script, const std::string& folder,
                       const std::string& complete = "the CSV files are complete") {
  if (script.empty() || !std::filesystem::exists(script)) {
    std::cout << tag << " plot script not found ('" << script << "'): no PNG" << std::endl;
    return;
  }
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + folder + "'";
  if (std::system(cmd.c_str()) != 0)
    std::cout << tag << " warning: '" << cmd << "' failed; " << complete << std::endl;
}

}  // namespace apps_plot

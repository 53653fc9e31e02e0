#pragma once
// The command line the study apps share: --preset, --prm, --set, --output, --resume,
// --print-parameters; the parameters applied in that order of precedence (built-in defaults <
// preset < file < single entries) and validated before anything is written; one error handler.
// Prm is an app's deal.II ParameterHandler wrapper (apply_preset, parse_file, set, print).
#include <boost/program_options.hpp>

#include <exception>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace apps_cli {

namespace po = boost::program_options;

/// Adds the shared options to o.
inline void add_common_options(po::options_description& o, const std::string& preset_help,
                               const std::string& output_help, const std::string& resume_help) {
  o.add_options()("help,h", "this help")(
      "preset", po::value<std::string>()->default_value("paper"), preset_help.c_str())(
      "prm", po::value<std::string>(), "parameter file (deal.II PRM format)")(
      "set", po::value<std::vector<std::string>>()->composing(),
      "override one entry: \"Section/Entry=value\" (repeatable; applied last)")(
      "output", po::value<std::string>(), output_help.c_str())("resume", resume_help.c_str())(
      "print-parameters", "print every parameter with its documentation and exit");
}

/// Parses the command line into vm.
inline po::variables_map parse(int argc, char** argv, const po::options_description& o) {
  po::variables_map vm;
  po::store(po::command_line_parser(argc, argv).options(o).run(), vm);
  po::notify(vm);
  return vm;
}

/// The preset, then the --prm file, then each --set entry.
template <class Prm>
void apply_parameter_sources(Prm& prm, const po::variables_map& vm) {
  prm.apply_preset(vm["preset"].as<std::string>());
  if (vm.count("prm")) prm.parse_file(vm["prm"].as<std::string>());
  if (vm.count("set"))
    for (const auto& s : vm["set"].as<std::vector<std::string>>()) prm.set(s);
}

/// A comma-separated list of numbers given to `option` ("0.5,1,1.5"); an item that is not a
/// number is an error naming the option and the item.
inline std::vector<double> parse_numbers(const std::string& option, const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos)
      throw std::invalid_argument(option + ": '" + item + "' is not a number (expected v1,v2,...)");
    v.push_back(x);
  }
  return v;
}

/// A comma-separated list of words ("frontal,45deg"), blanks around each item dropped.
inline std::vector<std::string> parse_words(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
    v.push_back(a == std::string::npos ? "" : item.substr(a, b - a + 1));
  }
  return v;
}

/// The results folder: --output, else results/<prefix><preset>.
inline std::string output_folder(const po::variables_map& vm, const std::string& prefix) {
  return vm.count("output") ? vm["output"].as<std::string>()
                            : "results/" + prefix + vm["preset"].as<std::string>();
}

/// Runs body() and returns its exit code; an error is printed as "<app>: error: ..." (a command
/// line error with a pointer to --help) and gives 1.
template <class Body>
int guarded(const char* app, Body body) {
  try {
    return body();
  } catch (const po::error& e) {
    std::cerr << app << ": " << e.what() << " (see --help)" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << app << ": error: " << e.what() << std::endl;
  }
  return 1;
}

}  // namespace apps_cli

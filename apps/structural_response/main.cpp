// structural_response: the drag study's canal flow against an elastic plate (DEM-FEM coupling).
//   structural_response [--preset quick|paper] [--prm f] [--set "Section/Entry=value"]...
//                       [--output DIR] [--resume] [--rigid-reference] [--print-parameters]
//                       [--sweep thickness|E --values v1,v2,...]
// Thin main: parse and validate the parameters, run the study or the sweep, one error handler.
#include <boost/program_options.hpp>

#include <iostream>
#include <sstream>

#include "response_parameters.h"
#include "response_run.h"

namespace po = boost::program_options;
namespace sr = structural_response;

namespace {
std::vector<double> parse_values(const std::string& s) {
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
      throw dem::Error("--values: '" + item + "' is not a number (expected v1,v2,...)");
    v.push_back(x);
  }
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  try {
    po::options_description opts("structural_response options");
    opts.add_options()("help,h", "this help")(
        "preset", po::value<std::string>()->default_value("paper"),
        "quick or paper: the drag study's canal presets")(
        "prm", po::value<std::string>(), "parameter file (deal.II PRM format)")(
        "set", po::value<std::vector<std::string>>()->composing(),
        "override one entry: \"Section/Entry=value\" (repeatable; applied last)")(
        "output", po::value<std::string>(), "results folder (default results/structural_<preset>)")(
        "resume", "continue from the checkpoints in the output folder (same parameters; "
                  "bitwise identical to an uninterrupted run at the same thread count)")(
        "rigid-reference", "also run the rigid-box reference (= --set \"Response/Rigid reference=run\")")(
        "print-parameters", "print every parameter with its documentation and exit")(
        "sweep", po::value<std::string>(), "design sweep over thickness (m) or E (Pa)")(
        "values", po::value<std::string>(), "the sweep's values, comma separated");
    po::variables_map vm;
    po::store(po::command_line_parser(argc, argv).options(opts).run(), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << opts << "\nParameters: see --print-parameters and docs/structural-response.md\n";
      return 0;
    }
    sr::Parameters prm;
    const std::string preset = vm["preset"].as<std::string>();
    prm.apply_preset(preset);
    if (vm.count("prm")) prm.parse_file(vm["prm"].as<std::string>());
    if (vm.count("set"))
      for (const auto& s : vm["set"].as<std::vector<std::string>>()) prm.set(s);
    if (vm.count("rigid-reference")) prm.set("Response/Rigid reference=run");
    const sr::ResponseParams p = prm.get();  // validates, before anything is written
    if (vm.count("print-parameters")) {
      prm.print(std::cout);
      return 0;
    }
    if (vm.count("values") && !vm.count("sweep"))
      throw dem::Error("--values needs --sweep thickness|E");
    std::ostringstream text;
    prm.print(text);
    const std::string out =
        vm.count("output") ? vm["output"].as<std::string>() : "results/structural_" + preset;
    const bool resume = vm.count("resume") > 0;
    if (vm.count("sweep")) {
      sr::run_sweep(p, out, text.str(), vm["sweep"].as<std::string>(),
                    vm.count("values") ? parse_values(vm["values"].as<std::string>())
                                       : std::vector<double>{},
                    resume);
      return 0;
    }
    const std::string summary = sr::run_study(p, out, text.str(), resume);
    std::cout << "[structural_response] results in " << out << " (summary " << summary << ")"
              << std::endl;
    return 0;
  } catch (const po::error& e) {
    std::cerr << "structural_response: " << e.what() << " (see --help)" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "structural_response: error: " << e.what() << std::endl;
  }
  return 1;
}

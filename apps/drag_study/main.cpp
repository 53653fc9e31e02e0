// drag_study: the canal of Favier et al. 2009 (J. Stat. Mech. P06012) hitting an obstacle.
//   drag_study [--preset quick|paper] [--prm file.prm] [--set "Section/Entry=value"]...
//              [--output DIR] [--resume] [--print-parameters]
// Thin main: parse and validate the parameters, run the study, one error handler.
#include <boost/program_options.hpp>

#include <iostream>
#include <sstream>

#include "parameters.h"
#include "study.h"

namespace po = boost::program_options;

int main(int argc, char** argv) {
  try {
    po::options_description opts("drag_study options");
    opts.add_options()("help,h", "this help")(
        "preset", po::value<std::string>()->default_value("paper"),
        "quick (reduced scene, a few minutes) or paper (the full 135 000-bead scene)")(
        "prm", po::value<std::string>(), "parameter file (deal.II PRM format)")(
        "set", po::value<std::vector<std::string>>()->composing(),
        "override one entry: \"Section/Entry=value\" (repeatable; applied last)")(
        "output", po::value<std::string>(), "results folder (default results/<preset>)")(
        "resume", "continue from the checkpoint in the results folder")(
        "print-parameters", "print every parameter with its documentation and exit");
    po::variables_map vm;
    po::store(po::command_line_parser(argc, argv).options(opts).run(), vm);
    po::notify(vm);
    if (vm.count("help")) {
      std::cout << opts << "\nParameters: see --print-parameters and docs/drag-study.md\n";
      return 0;
    }
    drag_study::Parameters prm;
    const std::string preset = vm["preset"].as<std::string>();
    prm.apply_preset(preset);
    if (vm.count("prm")) prm.parse_file(vm["prm"].as<std::string>());
    if (vm.count("set"))
      for (const auto& s : vm["set"].as<std::vector<std::string>>()) prm.set(s);
    const drag_study::StudyParams p = prm.get();  // validates, before anything is written
    if (vm.count("print-parameters")) {
      prm.print(std::cout);
      return 0;
    }
    std::ostringstream text;
    prm.print(text);
    const std::string out =
        vm.count("output") ? vm["output"].as<std::string>() : "results/" + preset;
    drag_study::DragStudy study(p, out, text.str());
    const std::string summary = study.run(vm.count("resume") > 0);
    std::cout << "[drag_study] results in " << out << " (summary " << summary << ")" << std::endl;
    return 0;
  } catch (const po::error& e) {
    std::cerr << "drag_study: " << e.what() << " (see --help)" << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "drag_study: error: " << e.what() << std::endl;
  }
  return 1;
}

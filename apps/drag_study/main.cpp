// drag_study: the canal of Favier et al. 2009 (J. Stat. Mech. P06012) hitting an obstacle.
//   drag_study [--preset quick|paper] [--prm file.prm] [--set "Section/Entry=value"]...
//              [--output DIR] [--resume] [--print-parameters]
// Thin main: parse and validate the parameters, run the study, one error handler.
#include <iostream>
#include <sstream>

#include "app_cli.h"
#include "study_parameters.h"
#include "study.h"

int main(int argc, char** argv) {
  return apps_cli::guarded("drag_study", [&] {
    apps_cli::po::options_description opts("drag_study options");
    apps_cli::add_common_options(
        opts, "quick (reduced scene, a few minutes) or paper (the full 135 000-bead scene)",
        "results folder (default results/<preset>)",
        "continue from the checkpoint in the results folder");
    const auto vm = apps_cli::parse(argc, argv, opts);
    if (vm.count("help")) {
      std::cout << opts << "\nParameters: see --print-parameters and docs/drag-study.md\n";
      return 0;
    }
    canal::StudyParameters prm;
    apps_cli::apply_parameter_sources(prm, vm);
    const canal::StudyParams p = prm.get();  // validates, before anything is written
    if (vm.count("print-parameters")) {
      prm.print(std::cout);
      return 0;
    }
    std::ostringstream text;
    prm.print(text);
    const std::string out = apps_cli::output_folder(vm, "");
    drag_study::DragStudy study(p, out, text.str());
    const std::string summary = study.run(vm.count("resume") > 0);
    std::cout << "[drag_study] results in " << out << " (summary " << summary << ")" << std::endl;
    return 0;
  });
}

// structural_response: the drag study's canal flow against an elastic plate (DEM-FEM coupling).
//   structural_response [--preset quick|paper] [--prm f] [--set "Section/Entry=value"]...
//                       [--output DIR] [--resume] [--rigid-reference] [--print-parameters]
//                       [--sweep thickness|E --values v1,v2,...]
//                       [--replay interface_loads.bin [--stride k]]
// Thin main: parse and validate the parameters, run the study or the sweep, one error handler.
#include <iostream>
#include <sstream>

#include "app_cli.h"
#include "processes.h"
#include "response_parameters.h"
#include "response_run.h"

namespace po = apps_cli::po;
namespace sr = structural_response;


int main(int argc, char** argv) {
  // (under mpiexec with several ranks it refuses: the coupling is distributed, this app is not)
  apps_procs::MpiRuntime mpi(argc, argv);
  return apps_procs::finish(apps_cli::guarded("structural_response", [&] {
    apps_procs::refuse_distributed("structural_response");
    po::options_description opts("structural_response options");
    apps_cli::add_common_options(opts, "quick or paper: the drag study's canal presets",
                                 "results folder (default results/structural_<preset>)",
                                 "continue from the checkpoints in the output folder (same "
                                 "parameters; bitwise identical to an uninterrupted run at the "
                                 "same thread count)");
    opts.add_options()(
        "rigid-reference", "also run the rigid-box reference (= --set \"Response/Rigid reference=run\")")(
        "sweep", po::value<std::string>(), "design sweep over thickness (m) or E (Pa)")(
        "values", po::value<std::string>(), "the sweep's values, comma separated")(
        "replay", po::value<std::string>(),
        "one-way: apply the interface loads recorded by a coupled case (its interface_loads.bin, "
        "Coupling/Record loads) to this parameter file's plate")(
        "stride", po::value<unsigned>()->default_value(1),
        "--replay: recorded intervals per structure step (>= 1)");
    const auto vm = apps_cli::parse(argc, argv, opts);
    if (vm.count("help")) {
      std::cout << opts << "\nParameters: see --print-parameters and docs/structural-response.md\n";
      return 0;
    }
    sr::Parameters prm;
    apps_cli::apply_parameter_sources(prm, vm);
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
    const std::string out = apps_cli::output_folder(vm, "structural_");
    const bool resume = vm.count("resume") > 0;
    if (vm.count("replay")) {
      const unsigned stride = vm["stride"].as<unsigned>();
      if (stride == 0) throw dem::Error("--stride 0 is not allowed; it must be >= 1");
      if (vm.count("sweep")) throw dem::Error("--replay runs alone: without --sweep");
      sr::run_replay(p, vm["replay"].as<std::string>(), stride, out, text.str(), resume);
      return 0;
    }
    if (vm.count("sweep")) {
      sr::run_sweep(p, out, text.str(), vm["sweep"].as<std::string>(),
                    vm.count("values") ? apps_cli::parse_numbers("--values", vm["values"].as<std::string>())
                                       : std::vector<double>{},
                    resume);
      return 0;
    }
    const std::string summary = sr::run_study(p, out, text.str(), resume);
    std::cout << "[structural_response] results in " << out << " (summary " << summary << ")"
              << std::endl;
    return 0;
  }));
}

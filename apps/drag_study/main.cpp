// drag_study: the canal of Favier et al. 2009 (J. Stat. Mech. P06012) hitting an obstacle.
//   drag_study [--preset quick|paper] [--prm file.prm] [--set "Section/Entry=value"]...
//              [--output DIR] [--resume] [--print-parameters]
//              [--sweep [--ratios r1,r2,...] [--flow-depth h] [--shapes frontal,45deg]]
//              [--flow-rule [--heights h1,h2,...] [--angles a1,a2,...] [--stage-time s]
//                           [--box length,width]]
// Thin main: parse and validate the parameters, run the study, the sweep (study_sweep.h) or the
// flow-rule check (flow_rule.h), one error handler. Under mpiexec (built with MPI) the study
// runs over the ranks (apps/common/processes.h); the sweep and the flow-rule check on one.
#include <iostream>
#include <sstream>

#include "app_cli.h"
#include "flow_rule.h"
#include "processes.h"
#include "study.h"
#include "study_parameters.h"
#include "study_sweep.h"

int main(int argc, char** argv) {
  apps_procs::MpiRuntime mpi(argc, argv);
  return apps_procs::finish(apps_cli::guarded("drag_study", [&] {
    apps_cli::po::options_description opts("drag_study options");
    apps_cli::add_common_options(
        opts, "quick (reduced scene, a few minutes) or paper (the full 135 000-bead scene)",
        "results folder (default results/<preset>)",
        "continue from the checkpoint in the results folder");
    opts.add_options()(
        "sweep", "the obstacle sweep of the paper's fig. 9: one study per shape and height, all "
                 "from one deposit (or each replaying one recorded inflow, Time/Inflow file), into "
                 "<output>/<shape>_r<ratio>/ and <output>/summary.csv")(
        "ratios", apps_cli::po::value<std::string>()->default_value("0.5,1,1.5,2,2.5,3,3.5"),
        "the sweep's target h_o / h_top, comma separated")(
        "flow-depth", apps_cli::po::value<double>()->default_value(0.031),
        "the sweep's reference h_top (m): h_o = ratio x this (default: the calibrated paper "
        "run's h_top at D_c)")(
        "shapes", apps_cli::po::value<std::string>()->default_value("frontal,45deg"),
        "the sweep's obstacle shapes, comma separated (frontal | 45deg)")(
        "flow-rule", "the flow model's check: steady flows of the study's grains (Grains, "
                     "Contact/Grain-grain) down a periodic rough incline, h_stop(theta) and "
                     "Pouliquen's flow rule, into <output>/ (docs/drag-study.md)")(
        "heights", apps_cli::po::value<std::string>()->default_value("4,6,8,12,16,24"),
        "--flow-rule: layer heights in mean diameters, comma separated")(
        "angles", apps_cli::po::value<std::string>()->default_value("28,27,26,25,24,23,22,21,20,19,18"),
        "--flow-rule: the stage angles (deg), strictly decreasing")(
        "stage-time", apps_cli::po::value<double>()->default_value(2.0),
        "--flow-rule: simulated time per stage (s), measured over its second half")(
        "box", apps_cli::po::value<std::string>()->default_value("20,10"),
        "--flow-rule: the periodic box's length (along the slope) and width in mean diameters");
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
    const std::string out = apps_cli::output_folder(vm, vm.count("flow-rule") ? "flow_rule_" : "");
    if (vm.count("flow-rule")) {
      apps_procs::refuse_distributed("--flow-rule");
      if (vm.count("sweep")) throw dem::Error("--flow-rule runs alone: without --sweep");
      drag_study::FlowRuleSpec spec;
      spec.heights_d = apps_cli::parse_numbers("--heights", vm["heights"].as<std::string>());
      spec.angles_deg = apps_cli::parse_numbers("--angles", vm["angles"].as<std::string>());
      spec.stage_time = vm["stage-time"].as<double>();
      const auto box = apps_cli::parse_numbers("--box", vm["box"].as<std::string>());
      if (box.size() != 2)
        throw dem::Error("--box = '" + vm["box"].as<std::string>() + "': expected length,width");
      spec.length_d = box[0], spec.width_d = box[1];
      const std::string summary = drag_study::run_flow_rule(p.scene, spec, out, vm.count("resume") > 0);
      std::cout << "[drag_study] flow-rule check in " << out << " (summary " << summary << ")" << std::endl;
      return 0;
    }
    if (vm.count("sweep")) {
      apps_procs::refuse_distributed("--sweep");
      drag_study::SweepSpec spec;
      spec.ratios = apps_cli::parse_numbers("--ratios", vm["ratios"].as<std::string>());
      spec.flow_depth = vm["flow-depth"].as<double>();
      spec.shapes = apps_cli::parse_words(vm["shapes"].as<std::string>());
      drag_study::run_sweep([&](canal::StudyParameters& q) { apps_cli::apply_parameter_sources(q, vm); },
                            spec, out, vm.count("resume") > 0);
      return 0;
    }
    std::ostringstream text;
    prm.print(text);
    drag_study::DragStudy study(p, out, text.str());
    const std::string summary = study.run(vm.count("resume") > 0);
    if (apps_procs::is_root())
      std::cout << "[drag_study] results in " << out << " (summary " << summary << ")" << std::endl;
    return 0;
  }));
}

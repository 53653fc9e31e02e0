#pragma once
// The flow-rule check's layer (flow_rule.h): the periodic rough chute scene, one sample of the
// layer's depth-averaged velocity, thickness and solid fraction, and the stages of one layer.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dem/simulation.h"
#include "flow_rule.h"

namespace drag_study {

struct LayerGeometry {
  double d = 0;             ///< mean diameter (m)
  double Lx = 0, Ly = 0;    ///< periodic box (m)
  double zb = 0;            ///< top of the base grains, the origin of h (m)
  long grains = 0;          ///< grains of the layer
  int nx = 0, ny = 0, nz = 0;  ///< the start lattice
  double a = 0, z0 = 0;     ///< its step (m) and lowest plane (m)
  double ztop = 0;          ///< the domain's top (m)
};
LayerGeometry layer_geometry(const canal::CanalParams& p, const FlowRuleSpec& s, double height_d);

/// The chute at `angle_deg`: the base plane, and with `grains` the fixed base and the layer at
/// rest (without: to be filled by load_checkpoint). The time step is set by the caller.
std::unique_ptr<dem::Simulation> build_layer(const canal::CanalParams& p, const LayerGeometry& g,
                                             double angle_deg, std::uint64_t seed, bool grains);

/// One sample of the layer's grains (the fixed base left out).
struct LayerSample {
  double u = 0, speed = 0;  ///< mass-weighted mean v_x and |v| (m/s)
  double h = 0, h_s = 0;    ///< thickness by the solid-fraction integral and by the half-core level (m)
  double phi_core = 0;
};
LayerSample measure_layer(const dem::Simulation& sim, const LayerGeometry& g);

/// The stages of one layer after the `done` ones (whose last checkpoint is in dir), down the
/// spec's angles until it arrests; every stage checkpoints and rewrites dir/stages.csv.
std::vector<FlowStage> run_layer(const canal::CanalParams& p, const FlowRuleSpec& s, double height_d,
                                 const std::string& dir, std::vector<FlowStage> done,
                                 std::mutex& print);

/// stages.csv, one row per stage (flow_rule.csv has the same columns for every layer).
void write_stages_csv(const std::string& path, const std::vector<FlowStage>& stages);
/// Reads it back (empty when the file does not exist); dem::Error naming the file when malformed.
std::vector<FlowStage> read_stages_csv(const std::string& path);

}  // namespace drag_study

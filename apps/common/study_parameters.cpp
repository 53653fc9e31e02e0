#include "study_parameters.h"

#include "text_format.h"
#include "dem/simulation.h"

#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace canal {

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace {

// The text of a deal.II exception without its file/line banner.
using apps_text::deal_message;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(dealii::Utilities::trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(dealii::Utilities::trim(cur));
  return out;
}

// Presets: overrides of the defaults (the defaults are the paper's scene).
const std::vector<std::pair<std::string, std::string>>& quick_preset() {
  static const std::vector<std::pair<std::string, std::string>> q = {
      {"Canal/Tank length", "0.4"},
      {"Canal/Flow zone length", "0.6"},
      {"Canal/Wall height", "0.25"},
      {"Grains/Number of particles", "10000"},
      {"Time/Time step fraction", "0.2"},
      {"Time/Deposition maximum time", "0.25"},
      {"Time/Deposition minimum time", "0.05"},
      {"Time/Deposition kinetic energy ratio", "1e-3"},
      {"Time/Flow time", "0.8"},
      {"Measurements/Moving average window", "0.05"},
      {"Measurements/Fine window step", "0.5"},
      {"Output/VTK interval", "0.1"},
  };
  return q;
}

// Declares entries in the handler's current subsection and remembers each entry's pattern
// under its full path (for the error messages of set()).
struct Declarer {
  ParameterHandler& prm;
  std::map<std::string, std::string>& pattern_of;
  std::vector<std::string> path;
  void enter(const std::string& s) {
    prm.enter_subsection(s);
    path.push_back(s);
  }
  void leave() {
    prm.leave_subsection();
    path.pop_back();
  }
  void entry(const std::string& name, const std::string& def, const Patterns::PatternBase& pat,
             const std::string& doc) {
    prm.declare_entry(name, def, pat, doc);
    std::string full;
    for (const auto& p : path) full += p + "/";
    pattern_of[full + name] = pat.description(Patterns::PatternBase::Text);
  }
};

// The scene: Canal, Obstacle, Grains, Contact.
void declare_scene(Declarer& d) {
  const double inf = Patterns::Double::max_double_value;

  d.enter("Canal");
  d.entry("Slope", "43", Patterns::Double(1, 89),
        "Canal inclination from horizontal (deg). Gravity in the canal frame is "
        "9.81 (sin a, -cos a, 0).");
  d.entry("Tank length", "1.0", Patterns::Double(0.05, 10),
        "Tank length upstream of the gate (m); the tank spans x in [0, this].");
  d.entry("Flow zone length", "1.0", Patterns::Double(0.1, 10),
        "Length of the flow zone from the gate to the canal's end (m).");
  d.entry("Width", "0.2", Patterns::Double(0.02, 2), "Canal width W (m); walls at z = 0 and z = W.");
  d.entry("Wall height", "0.5", Patterns::Double(0.01, 5),
        "Height of the lateral walls and of the gate (m). The tank lattice fills the tank up to "
        "this height at most.");
  d.entry("Gate opening", "0.10", Patterns::Double(0.001, 5),
        "Height of the slot at the base that the gate is lifted to (m), at most the wall height. "
        "The gate is a box closing the tank's lower end (x = Tank length); when the deposit has "
        "settled it rises along the base normal at constant speed for Gate opening time, then "
        "stops, and the tank discharges through the slot (the experiment's manual gate). The "
        "default is the calibrated value (docs/drag-study.md, the calibration): the opening that "
        "gives the steady flow depth at D_s = 5 l_o of the paper. A value at or above the "
        "deposit's depth releases the tank as a dam break.");
  d.entry("Gate opening time", "0.1", Patterns::Double(1e-4, 10),
        "Time the gate takes to rise to its opening (s); a hand-lifted gate takes about 0.1 s.");
  d.entry("Gate thickness", "0.01", Patterns::Double(1e-4, 1),
        "Thickness of the gate box along the canal (m).");
  d.leave();

  d.enter("Obstacle");
  d.entry("Present", "true", Patterns::Bool(), "Whether the obstacle is in the canal.");
  d.entry("Shape", "frontal", Patterns::Selection("frontal|45deg"),
        "frontal: a flat plate facing the flow; 45deg: a square prism (side l_o/sqrt 2) yawed "
        "45 deg about y, an edge pointing upstream, projected width l_o.");
  d.entry("Height", "0.04", Patterns::Double(0.001, 1), "Obstacle height h_o (m).");
  d.entry("Width", "0.04", Patterns::Double(0.001, 1), "Obstacle width l_o across the flow (m).");
  d.entry("Thickness", "0.02", Patterns::Double(0.001, 1),
        "Frontal plate thickness along the flow (m); unused for 45deg.");
  d.entry("Distance from canal end", "0.05", Patterns::Double(0.001, 10),
        "Distance from the obstacle's upstream face (or edge) to the canal's end (m).");
  d.leave();

  d.enter("Grains");
  d.entry("Mean radius", "2.466e-3", Patterns::Double(1e-4, 0.05), "Mean bead radius R_m (m).");
  d.entry("Radius scatter", "0.02", Patterns::Double(0, 0.49),
        "dR: radius uniform in [R_m (1 - dR), R_m (1 + dR)].");
  d.entry("Density", "2500", Patterns::Double(1, 1e5), "Bead density (kg/m^3).");
  d.entry("Number of particles", "135000", Patterns::Integer(0, 20000000),
        "Beads placed in the tank; 0: computed from the fill volume and solid fraction.");
  d.entry("Fill volume", "0.015", Patterns::Double(0, 10),
        "Bulk volume of the deposit (m^3), used when Number of particles = 0 (paper: 15 l).");
  d.entry("Fill solid fraction", "0.565", Patterns::Double(0.01, 0.74),
        "Solid fraction of the deposit, used when Number of particles = 0.");
  d.entry("Lattice spacing", "1.05", Patterns::Double(1.001, 3),
        "Initial lattice step in units of the largest bead diameter (> 1: no overlap).");
  d.entry("Jitter", "0.8", Patterns::Double(0, 0.999),
        "Random displacement of each lattice site per axis, as a fraction of half the gap.");
  d.entry("Seed", "1", Patterns::Integer(0), "Seed of the radius and jitter generator.");
  d.leave();

  d.enter("Contact");
  d.entry("Normal law", "walton-braun", Patterns::Selection("walton-braun|spring-dashpot"),
        "walton-braun: hysteretic spring of eqs (3)-(5); spring-dashpot: linear Hooke with "
        "viscous damping from e_n (for comparisons with peers).");
  d.entry("Pair source", "table", Patterns::Selection("table|local"),
        "table: Table 1(b) pair values below; local: k_n^1, k_s^1 derived from Table 1(a) E, nu "
        "and the mean radius by eqs (4) and (6) (e_n and phi still from the table).");
  struct Pair {
    const char* name;
    canal::PairEntry e;
    double E, nu;
  };
  const Pair pairs[] = {{"Grain-grain", {25000, 0.5, 5250, 30}, 1e7, 0.21},
                        {"Grain-obstacle", {25000, 0.5, 6490, 18}, 1e7, 0.34},
                        {"Grain-wall", {964, 0.5, 566, 19}, 1e7 / 26, 0.31}};
  for (const Pair& p : pairs) {
    d.enter(p.name);
    d.entry("kn1", dealii::Utilities::to_string(p.e.kn1), Patterns::Double(1e-3, inf),
          "Loading normal stiffness k_n^1 (N/m).");
    d.entry("en", dealii::Utilities::to_string(p.e.en), Patterns::Double(0.01, 1),
          "Normal restitution coefficient e_n (k_n^2 = k_n^1 / e_n^2).");
    d.entry("ks1", dealii::Utilities::to_string(p.e.ks1), Patterns::Double(0, inf),
          "Loading tangential stiffness k_s^1 (N/m).");
    d.entry("phi", dealii::Utilities::to_string(p.e.phi_deg), Patterns::Double(0, 89.9),
          "Friction angle (deg): |F_s| <= F_n tan(phi).");
    std::ostringstream E;
    E.precision(10);
    E << p.E;
    d.entry("E", E.str(), Patterns::Double(1e-6, inf),
          "Table 1(a) local stiffness parameter E of the partner material (N/m^2; grain for "
          "Grain-grain), used when Pair source = local.");
    d.entry("nu", dealii::Utilities::to_string(p.nu), Patterns::Double(0.001, 0.499),
          "Table 1(a) Poisson coefficient of the partner material, used when Pair source = "
          "local.");
    d.leave();
  }
  d.leave();
}

// The run: Time, Measurements, Output.
void declare_run(Declarer& d) {
  d.enter("Time");
  d.entry("Time step fraction", "0.1",
        Patterns::Double(1e-4, dem::SimulationParams{}.max_dt_fraction),
        "dt = this fraction of the engine's critical step (stiffest branch k_n^2, smallest mass; "
        "the engine refuses more than its bound, dem::SimulationParams::max_dt_fraction = 0.2, "
        "where a dense elastic packing still keeps its energy).");
  d.entry("Verlet skin", "0", Patterns::Double(0, 2),
        "Neighbour-list skin in mean diameters; 0: the engine's default (0.2 d). The lists are "
        "rebuilt when two beads may have closed by the skin (from the spread of their "
        "displacements since the build: a flow that moves as a whole keeps its lists) or a bead "
        "on a wall: a larger skin means fewer rebuilds but longer lists. Changes only the cost, "
        "not the result beyond round-off.");
  d.entry("Sleep speed", "0", Patterns::Double(0, 10),
        "Sleeping grains (m/s; 0: off): a bead slower than this (and its rim speed r|w|) for "
        "'Sleep steps' steps is frozen and the contacts between frozen beads are skipped, until "
        "an impact, a removed partner or a wall change wakes it (docs/performance.md). Saves time "
        "while the tank settles; the gate's removal wakes every bead.");
  d.entry("Sleep steps", "1000", Patterns::Integer(1),
        "Steps a bead must stay below 'Sleep speed' before it sleeps; also the interval of the "
        "full check of the sleeping region's edge.");
  d.entry("Maximum wall overlap", "0.9", Patterns::Double(0.01, 1),
        "Guard: the run stops when a bead sinks deeper than this fraction of its radius into a "
        "wall (base, lateral walls, gate, obstacle); at 1 its centre would reach the surface. "
        "With Table 1(b)'s soft grain-wall pair (k_n1 = 964 N/m, 26 x softer than grain-grain) "
        "the force chains of the jammed zone in front of the obstacle press base beads more than "
        "half a radius deep (paper preset: 0.50 r at t = 0.70 s), hence 0.9. Only a guard: it "
        "does not change the result of a run that passes it; may change on --resume.");
  d.entry("Deposition minimum time", "0.1", Patterns::Double(0, 100),
        "The deposition lasts at least this long (s).");
  d.entry("Deposition maximum time", "1.0", Patterns::Double(0, 100),
        "The gate opens at this time at the latest (s).");
  d.entry("Deposition kinetic energy ratio", "1e-4", Patterns::Double(0, 1),
        "Deposition ends when the kinetic energy is below this ratio times the potential energy "
        "scale sum(m) |g| d_mean (lifting every bead by one mean diameter).");
  d.entry("Flow time", "3.0", Patterns::Double(0, 100),
        "Simulated time after the gate opens (s).");
  d.entry("Deposit file", "", Patterns::Anything(),
        "Start from a settled deposit instead of settling the tank: an engine checkpoint, the "
        "checkpoint/deposit.ckpt that every run writes into its output folder when its gate "
        "opens. Its beads replace the tank lattice; its scene must equal this one (materials, "
        "pairs, walls) except the obstacle wall, which takes this run's shape and height (a "
        "sweep of obstacles, or a calibration of the gate, on one deposit); the gate then opens "
        "at once. Empty: settle here.");
  d.entry("Inflow file", "", Patterns::Anything(),
        "Replay a recorded inflow (the inflow.bin of a run with Measurements/Inflow record "
        "distance > 0) into a short canal: base and side walls from upstream of the recorded "
        "section to the canal's end, no tank, no gate (the flow time counted from the recorded "
        "run's gate opening, the recorded run's time step); how the record enters: Inflow mode. "
        "The obstacle, the windows and the measurements are this run's. Empty: the whole canal "
        "from its tank.");
  d.entry("Inflow mode", "slab", Patterns::Selection("slab|crossings"),
        "slab: every Inflow interval the grains of the recorded slab just upstream of the "
        "section (Measurements/Inflow slab length) take their recorded states, a grain new to "
        "the slab entering there; between two calls, and once past the section, they move "
        "freely: the flow past the section is pushed by the recorded grains behind it. "
        "crossings: every grain that crossed the section enters at its recorded time and state "
        "(Inflow shift); nothing pushes the replayed flow from behind, and a dense flow's grains "
        "then wait for their places (the flux falls behind the record). The walls start the "
        "slab's length (slab) or Inflow shift radii (crossings), plus two radii, upstream of "
        "the section.");
  d.entry("Inflow shift", "2", Patterns::Double(0, 10),
        "Inflow mode = crossings: a replayed grain whose recorded place is taken (an overlap "
        "above 5 % of the smaller radius with a grain of the replay) enters at the nearest "
        "place upstream along the canal where it only touches the grains in its way, when that "
        "place is at most this many of its radii from the recorded one; otherwise it waits for "
        "a later call. 0: every such grain waits.");
  d.leave();

  d.enter("Measurements");
  d.entry("Inflow record distance", "0", Patterns::Double(0, 10),
        "Record the inflow through the section this far upstream of the obstacle's upstream "
        "face (m) during the flow, into inflow.bin (the input of Time/Inflow file): every grain "
        "that crosses it, once, with its time, radius, position, velocity and spin at the first "
        "observation (every Inflow interval) after the crossing, and at every observation the "
        "states of the grains in the slab upstream of it (Inflow slab length); 0: no recording.");
  d.entry("Inflow slab length", "2", Patterns::Double(0, 20),
        "Length along the canal of the recorded slab just upstream of the inflow's section, in "
        "mean diameters (its frames drive a replay with Time/Inflow mode = slab; about 90 bytes "
        "per grain in the slab per observation); 0: crossings only.");
  d.entry("Inflow interval", "1e-4", Patterns::Double(1e-6, 1),
        "The interval of the inflow's recording and of its replay (s): every crossing grain is "
        "recorded at the first observation after its crossing, and the slab at every "
        "observation; a replay applies each frame at the call at its time (frames without one "
        "are skipped, and counted), so a replay should use its recording's value. Between two "
        "calls the slab's grains move freely; the shorter this is, the closer they stay to the "
        "recorded ones.");
  d.entry("Sample interval", "1e-3", Patterns::Double(1e-6, 1),
        "Interval of the obstacle-load and thickness samples (s).");
  d.entry("Profile interval", "1e-2", Patterns::Double(1e-6, 1),
        "Interval of the velocity and solid-fraction profile samples (s).");
  d.entry("Moving average window", "0.05", Patterns::Double(0, 10),
        "Centred moving-average window of the load history (s).");
  d.entry("Window positions", "2.5, 5, 7.5, 10, 12.5",
        Patterns::List(Patterns::Double(0.1, 1000), 1, 50),
        "D_s/l_o of the paper's windows (thickness, wall, centre and basal profiles).");
  d.entry("Fine window step", "0.25", Patterns::Double(0.01, 10),
        "D_s/l_o step of the centre-line windows used to detect D_c.");
  d.entry("Fine window first", "0.5", Patterns::Double(0.01, 1000),
        "Nearest fine window (D_s/l_o).");
  d.entry("Fine window last", "12.5", Patterns::Double(0.01, 1000),
        "Farthest fine window (D_s/l_o).");
  d.entry("Window side", "8", Patterns::Double(0.5, 100),
        "Side of the square (X, Z) windows, in mean diameters (paper: about 8 x 8 grains).");
  d.entry("Wall band", "0.8", Patterns::Double(0.01, 10),
        "D_out: lateral-wall profiles use grains within this many mean diameters of a wall.");
  d.entry("Velocity bin height", "0.5", Patterns::Double(0.01, 10),
        "Height of the velocity-profile bins, in mean diameters.");
  d.entry("Solid fraction step", "0.1", Patterns::Double(0.001, 10),
        "Altitude step dy of the solid-fraction slices, in mean diameters.");
  d.entry("Profile height", "0.1", Patterns::Double(0.001, 5),
        "Profiles cover y in [0, this) (m).");
  d.entry("Basal layer", "1.0", Patterns::Double(0.1, 10),
        "Basal lateral profiles use grains with y_centre below this many mean diameters.");
  d.entry("Basal bin width", "1.0", Patterns::Double(0.1, 10),
        "Width of the basal-profile bins across the canal, in mean diameters.");
  d.entry("Influence drop", "0.05", Patterns::Double(0.001, 0.9),
        "D_c, the paper's rule (sec. 5.1, fig. 7): the relative drop of the basal lateral "
        "profile's central part (|z - W/2| < l_o/2) against its flanks, below the undisturbed "
        "flow's ratio (the reference windows), that marks the slowing. Walking from the farthest "
        "influence window toward the obstacle, D_c is where the drop first exceeds this value "
        "(interpolated). The summary also reports D_c at 3 % and 10 %.");
  d.entry("Influence windows", "2.5, 3, 3.5, 3.75, 4, 4.5, 5",
        Patterns::List(Patterns::Double(0.1, 1000), 2, 50),
        "D_s/l_o of the windows whose basal lateral profiles locate D_c.");
  d.entry("Influence reference windows", "7.5, 10, 12.5",
        Patterns::List(Patterns::Double(0.1, 1000), 1, 20),
        "D_s/l_o of the windows whose basal lateral profiles give the undisturbed flow's "
        "centre-to-flank ratio.");
  d.entry("Influence window lengths", "8, 4, 2", Patterns::List(Patterns::Double(0.5, 100), 1, 5),
        "Lengths along the flow of the influence windows, in mean diameters; the first gives "
        "D_c, the others its sensitivity to the window's length.");
  d.entry("Influence wall margin", "2", Patterns::Double(0, 20),
        "Flank bins closer than this many mean diameters to a lateral wall are left out of the "
        "centre-to-flank ratio.");
  d.entry("Steady tolerance", "0.10", Patterns::Double(0.001, 1),
        "Steady phase: allowed relative deviation of the moving-averaged load from its level.");
  d.leave();

  d.enter("Output");
  d.entry("VTK interval", "0.05", Patterns::Double(0, 100),
        "Simulated time between particle and obstacle VTK snapshots (s); 0: none.");
  d.entry("Checkpoint interval", "10", Patterns::Double(0, 1e4),
        "Wall-clock minutes between checkpoints; 0: none (a final one is always written).");
  d.entry("Progress interval", "5", Patterns::Double(0.01, 1e4),
        "Wall-clock seconds between progress lines.");
  d.entry("Plots", "true", Patterns::Bool(),
        "Run scripts/plot_drag_study.py on the results at the end.");
  d.entry("Energy ledger", "false", Patterns::Bool(),
        "Book the engine's energy ledger every step (kinetic, gravitational and contact elastic "
        "energy, the normal and friction losses, the energy of removed beads) and write its "
        "balance to summary.json. It sums every contact each step through the per-pair loop, so "
        "the run is several times slower; not with Time/Sleep speed > 0.");
  d.leave();
}

}  // namespace

StudyParameters::StudyParameters() {
  Declarer d{prm_, pattern_of_, {}};
  declare_scene(d);
  declare_run(d);
}

void StudyParameters::apply_preset(const std::string& name) {
  if (name == "paper") {
    preset_ = name;
    return;
  }
  if (name != "quick")
    throw dem::Error("--preset '" + name + "' is unknown; allowed: quick | paper");
  preset_ = name;
  for (const auto& [path, value] : quick_preset()) set_path(path, value, "preset quick");
}

void StudyParameters::set_path(const std::string& path, const std::string& value,
                          const std::string& origin) {
  const auto parts = split(path, '/');
  if (parts.size() < 2 || parts.back().empty())
    throw dem::Error(origin + ": '" + path + "' is not of the form Section/Entry");
  const auto it = pattern_of_.find([&] {
    std::string s;
    for (std::size_t k = 0; k < parts.size(); ++k) s += (k ? "/" : "") + parts[k];
    return s;
  }());
  if (it == pattern_of_.end()) {
    std::string near;
    for (const auto& kv : pattern_of_)
      if (kv.first.find(parts.back()) != std::string::npos) near += " '" + kv.first + "'";
    throw dem::Error(origin + ": unknown parameter '" + path + "'" +
                     (near.empty() ? std::string(" (see --print-parameters)")
                                   : "; did you mean" + near + "?"));
  }
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) prm_.enter_subsection(parts[k]);
  try {
    prm_.set(parts.back(), value);
  } catch (const std::exception&) {
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) prm_.leave_subsection();
    throw dem::Error(origin + ": parameter '" + it->first + "' = '" + value +
                     "' is not allowed; allowed: " + it->second);
  }
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) prm_.leave_subsection();
}

void StudyParameters::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw dem::Error("--set '" + assignment + "': expected \"Section/Entry=value\"");
  set_path(dealii::Utilities::trim(assignment.substr(0, eq)),
           dealii::Utilities::trim(assignment.substr(eq + 1)), "--set");
}

void StudyParameters::parse_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw dem::Error("--prm: cannot open parameter file '" + path + "'");
  try {
    prm_.parse_input(in, path, "", true);
  } catch (const std::exception& e) {
    throw dem::Error("parameter file '" + path + "': " + deal_message(e));
  }
}

void StudyParameters::print(std::ostream& out) const {
  out << "# drag_study parameters (preset " << preset_ << " applied); every entry with its\n"
      << "# documentation and allowed values. Use as a --prm file or with --set \"A/B=value\".\n";
  prm_.print_parameters(out, ParameterHandler::PRM);
}

StudyParams StudyParameters::get() const {
  StudyParams s;
  s.preset = preset_;
  auto& c = s.scene;
  auto& P = prm_;
  P.enter_subsection("Canal");
  c.slope_deg = P.get_double("Slope");
  c.tank_length = P.get_double("Tank length");
  c.flow_length = P.get_double("Flow zone length");
  c.width = P.get_double("Width");
  c.wall_height = P.get_double("Wall height");
  c.gate_opening = P.get_double("Gate opening");
  c.gate_opening_time = P.get_double("Gate opening time");
  c.gate_thickness = P.get_double("Gate thickness");
  P.leave_subsection();
  P.enter_subsection("Obstacle");
  c.obstacle = P.get_bool("Present");
  c.obstacle_shape = P.get("Shape");
  c.h_o = P.get_double("Height");
  c.l_o = P.get_double("Width");
  c.thickness = P.get_double("Thickness");
  c.face_from_end = P.get_double("Distance from canal end");
  P.leave_subsection();
  P.enter_subsection("Grains");
  c.radius = P.get_double("Mean radius");
  c.radius_scatter = P.get_double("Radius scatter");
  c.density = P.get_double("Density");
  c.n_particles = P.get_integer("Number of particles");
  c.fill_volume = P.get_double("Fill volume");
  c.fill_solid_fraction = P.get_double("Fill solid fraction");
  c.lattice_spacing = P.get_double("Lattice spacing");
  c.jitter = P.get_double("Jitter");
  c.seed = std::uint64_t(P.get_integer("Seed"));
  P.leave_subsection();
  P.enter_subsection("Contact");
  c.normal_law = P.get("Normal law") == "walton-braun" ? dem::NormalLawKind::WaltonBraun
                                                      : dem::NormalLawKind::LinearSpringDashpot;
  c.derive_from_local = P.get("Pair source") == "local";
  auto pair = [&](const char* name, canal::PairEntry& e, double& E, double& nu) {
    P.enter_subsection(name);
    e = {P.get_double("kn1"), P.get_double("en"), P.get_double("ks1"), P.get_double("phi")};
    E = P.get_double("E");
    nu = P.get_double("nu");
    P.leave_subsection();
  };
  pair("Grain-grain", c.grain_grain, c.E_grain, c.nu_grain);
  pair("Grain-obstacle", c.grain_obstacle, c.E_obstacle, c.nu_obstacle);
  pair("Grain-wall", c.grain_wall, c.E_wall, c.nu_wall);
  P.leave_subsection();
  P.enter_subsection("Time");
  c.dt_fraction = P.get_double("Time step fraction");
  c.skin = P.get_double("Verlet skin") * 2 * c.radius;
  c.max_wall_overlap = P.get_double("Maximum wall overlap");
  c.sleep_speed = P.get_double("Sleep speed");
  c.sleep_steps = int(P.get_integer("Sleep steps"));
  s.deposition_min_time = P.get_double("Deposition minimum time");
  s.deposition_max_time = P.get_double("Deposition maximum time");
  s.deposition_ke_ratio = P.get_double("Deposition kinetic energy ratio");
  s.flow_time = P.get_double("Flow time");
  s.deposit_file = P.get("Deposit file");
  s.inflow_file = P.get("Inflow file");
  s.inflow_shift = P.get_double("Inflow shift");
  s.inflow_mode = P.get("Inflow mode");
  P.leave_subsection();
  P.enter_subsection("Measurements");
  s.inflow_record_distance = P.get_double("Inflow record distance");
  s.inflow_slab_grains = P.get_double("Inflow slab length");
  s.sample_interval = P.get_double("Sample interval");
  s.inflow_interval = P.get_double("Inflow interval");
  s.profile_interval = P.get_double("Profile interval");
  s.moving_average = P.get_double("Moving average window");
  s.ds_over_lo.clear();
  for (const auto& v : dealii::Utilities::split_string_list(P.get("Window positions")))
    s.ds_over_lo.push_back(dealii::Utilities::string_to_double(v));
  s.fine_ds_step = P.get_double("Fine window step");
  s.fine_ds_min = P.get_double("Fine window first");
  s.fine_ds_max = P.get_double("Fine window last");
  s.window_grains = P.get_double("Window side");
  s.d_out_grains = P.get_double("Wall band");
  s.profile_dy_grains = P.get_double("Velocity bin height");
  s.phi_dy_grains = P.get_double("Solid fraction step");
  s.profile_height = P.get_double("Profile height");
  s.basal_layer_grains = P.get_double("Basal layer");
  s.basal_dz_grains = P.get_double("Basal bin width");
  s.influence_drop = P.get_double("Influence drop");
  auto list = [&](const char* name) {
    std::vector<double> v;
    for (const auto& x : dealii::Utilities::split_string_list(P.get(name)))
      v.push_back(dealii::Utilities::string_to_double(x));
    return v;
  };
  s.influence_ds = list("Influence windows");
  s.influence_ref_ds = list("Influence reference windows");
  s.influence_lengths = list("Influence window lengths");
  s.influence_wall_margin = P.get_double("Influence wall margin");
  s.steady_tolerance = P.get_double("Steady tolerance");
  P.leave_subsection();
  P.enter_subsection("Output");
  s.vtk_interval = P.get_double("VTK interval");
  s.checkpoint_minutes = P.get_double("Checkpoint interval");
  s.progress_seconds = P.get_double("Progress interval");
  s.plots = P.get_bool("Plots");
  c.track_energy = P.get_bool("Energy ledger");
  P.leave_subsection();

  // --- cross-checks: each names the entries involved and their values
  auto fail = [](const std::string& m) { throw dem::Error("inconsistent parameters: " + m); };
  std::ostringstream m;
  canal::validate(c);
  if (c.obstacle_shape == "45deg" && c.face_from_end <= c.l_o)
    fail("Obstacle/Distance from canal end = " + std::to_string(c.face_from_end) +
         " m must exceed the 45deg prism's length along the flow, Obstacle/Width = " +
         std::to_string(c.l_o) + " m");
  if (c.obstacle_shape == "frontal" && c.face_from_end <= c.thickness)
    fail("Obstacle/Distance from canal end = " + std::to_string(c.face_from_end) +
         " m must exceed Obstacle/Thickness = " + std::to_string(c.thickness) + " m");
  const double d = 2 * c.radius;
  const double side = s.window_grains * d;
  double far = 0;
  for (double r : s.ds_over_lo) far = std::max(far, r);
  far = std::max(far, s.fine_ds_max);
  for (double r : s.influence_ds) far = std::max(far, r);
  for (double r : s.influence_ref_ds) far = std::max(far, r);
  if (far * c.l_o + 0.5 * side > c.flow_length - c.face_from_end)
    fail("the farthest window (D_s/l_o = " + std::to_string(far) + ", l_o = " +
         std::to_string(c.l_o) + " m, half side " + std::to_string(0.5 * side) +
         " m) reaches past the gate: Canal/Flow zone length = " + std::to_string(c.flow_length) +
         " m minus Obstacle/Distance from canal end must be larger, or the windows nearer");
  if (!s.deposit_file.empty() && !std::ifstream(s.deposit_file))
    fail("Time/Deposit file = '" + s.deposit_file + "' cannot be read; allowed: an engine "
         "checkpoint (a run's checkpoint/deposit.ckpt), or empty to settle the tank");
  if (!s.inflow_file.empty() && !std::ifstream(s.inflow_file))
    fail("Time/Inflow file = '" + s.inflow_file + "' cannot be read; allowed: a recorded inflow "
         "(a run's inflow.bin), or empty for the whole canal");
  if (!s.inflow_file.empty() && !s.deposit_file.empty())
    fail("Time/Inflow file and Time/Deposit file are both set; allowed: one of them (a replayed "
         "inflow has no tank to deposit)");
  if (!s.inflow_file.empty() && s.inflow_record_distance > 0)
    fail("Measurements/Inflow record distance = " + std::to_string(s.inflow_record_distance) +
         " with Time/Inflow file set; allowed: 0 (a replay records nothing)");
  if (s.inflow_record_distance > 0 &&
      !(s.inflow_record_distance < c.flow_length - c.face_from_end - c.gate_thickness))
    fail("Measurements/Inflow record distance = " + std::to_string(s.inflow_record_distance) +
         " m reaches the gate; allowed: (0, " +
         std::to_string(c.flow_length - c.face_from_end - c.gate_thickness) +
         ") m (Canal/Flow zone length - Obstacle/Distance from canal end - Canal/Gate thickness)");
  if (s.fine_ds_min > s.fine_ds_max)
    fail("Measurements/Fine window first = " + std::to_string(s.fine_ds_min) +
         " exceeds Fine window last = " + std::to_string(s.fine_ds_max));
  if (side > c.width)
    fail("Measurements/Window side = " + std::to_string(s.window_grains) + " diameters (" +
         std::to_string(side) + " m) exceeds Canal/Width = " + std::to_string(c.width) + " m");
  if (s.deposition_min_time > s.deposition_max_time)
    fail("Time/Deposition minimum time = " + std::to_string(s.deposition_min_time) +
         " s exceeds Deposition maximum time = " + std::to_string(s.deposition_max_time) + " s");
  if (s.profile_interval < s.sample_interval)
    fail("Measurements/Profile interval = " + std::to_string(s.profile_interval) +
         " s is below Sample interval = " + std::to_string(s.sample_interval) + " s");
  if (s.profile_height < 4 * d)
    fail("Measurements/Profile height = " + std::to_string(s.profile_height) +
         " m must be at least 4 mean diameters (" + std::to_string(4 * d) + " m)");
  return s;
}

}  // namespace canal

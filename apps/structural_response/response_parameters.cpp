#include "response_parameters.h"

#include "text_format.h"

#include <cmath>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>
#include <deal.II/base/utilities.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "study_parameters.h"

namespace structural_response {

namespace Patterns = dealii::Patterns;

namespace {

using apps_text::deal_message;

const char* const kOwnSections[] = {"Structure/", "Coupling/", "Response/"};

std::string str(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace

structure::Material material_preset(const std::string& name) {
  if (name == "aluminium") return structure::Material::aluminium();
  if (name == "steel") return structure::Material::steel();
  if (name == "polycarbonate") return structure::Material::polycarbonate();
  throw dem::Error("Structure/Material = '" + name +
                   "' has no preset; allowed: aluminium | steel | polycarbonate (or custom)");
}

double preset_yield_strength(const std::string& name) {
  if (name == "aluminium") return 240e6;
  if (name == "steel") return 235e6;
  if (name == "polycarbonate") return 60e6;
  return 0;
}

struct Parameters::Impl {
  canal::StudyParameters base;                 // canal, flow, measurements, output
  std::map<std::string, std::string> pattern;  // own entries: full path -> allowed values
};

Parameters::Parameters() : impl_(std::make_unique<Impl>()) {
  auto& P = impl_->base.handler();
  std::string section;
  auto entry = [&](const std::string& name, const std::string& def,
                   const Patterns::PatternBase& pat, const std::string& doc) {
    P.declare_entry(name, def, pat, doc);
    impl_->pattern[section + "/" + name] = pat.description(Patterns::PatternBase::Text);
  };
  const double inf = Patterns::Double::max_double_value;
  const auto al = structure::Material::aluminium();

  section = "Structure";
  P.enter_subsection(section);
  entry("Material", "aluminium", Patterns::Selection("aluminium|steel|polycarbonate|custom"),
        "Plate material: aluminium (E 70 GPa, nu 0.33, rho 2700), steel (210 GPa, 0.30, 7850), "
        "polycarbonate (2.4 GPa, 0.37, 1200) or custom (the three entries below). The plate's "
        "geometry is Obstacle/Width (across the flow), Height, Thickness (along the flow), its "
        "upstream face at Obstacle/Distance from canal end; it is clamped at its base (y = 0).");
  entry("Young's modulus", str(al.youngs_modulus), Patterns::Double(1e3, 1e15),
        "E (Pa), used when Material = custom (the real solid's modulus, not the DEM contact E). "
        "Up to 1e15: a plate 1000 x stiffer than steel, for rigid-limit runs.");
  entry("Poisson ratio", str(al.poisson_ratio), Patterns::Double(-0.99, 0.499),
        "nu, used when Material = custom.");
  entry("Density", str(al.density), Patterns::Double(1, 1e5),
        "rho (kg/m^3), used when Material = custom.");
  entry("Yield strength", "0", Patterns::Double(0, 1e11),
        "f_y (Pa) of the utilisation figures (peak recovered von Mises stress and largest "
        "nominal root stress over f_y; characteristic values, no partial factor). 0: the "
        "material preset's: aluminium EN AW-6061 T6 240 MPa (EN 1999-1-1, 0.2 % proof strength), "
        "steel S235 235 MPa (EN 1993-1-1), polycarbonate 60 MPa; a custom material needs a value "
        "here, else no utilisation is reported.");
  entry("FE degree", "2", Patterns::Integer(1, 3),
        "Degree p of the Lagrange elements FE_Q(p)^3 (Q1 locks in bending on one cell through "
        "the thickness; Q2 is the default).");
  entry("Refinement", "0", Patterns::Integer(0, int(structure::Parameters::max_refinement)),
        "Global refinements of the near-cubic coarse mesh (cells of the plate thickness). The 4 x "
        "4 cm x 5 mm plate: 0 -> 64 cells, 2 601 DoFs (Q2); 1 -> 512 cells, 17 391 DoFs.");
  entry("Rayleigh mass", "0", Patterns::Double(0, inf),
        "Rayleigh damping C = a M + b K: a (1/s). 0: undamped (the impulse balance is exact).");
  entry("Rayleigh stiffness", "0", Patterns::Double(0, inf),
        "Rayleigh damping b (s). 0: set from Damping ratio.");
  entry("Damping ratio", "0.005", Patterns::Double(0, 1),
        "Physical damping: the damping ratio zeta of the plate's first bending mode, "
        "stiffness-proportional: b = 2 zeta / omega_1, omega_1 the clamped plate's "
        "Euler-Bernoulli estimate; modes above it are damped in proportion to their frequency. "
        "The default 0.5 % is a structural value for a bolted metal member (EN 1991-1-4 Annex F: "
        "logarithmic decrement 0.02-0.03 for welded and bolted steel, zeta = delta / (2 pi)); a "
        "material value, not a stabiliser: the coupled run is stable with 0 (Rho infinity "
        "removes the modes the step does not resolve). Must be 0 when Rayleigh stiffness is "
        "set.");
  entry("Rho infinity", "0.8", Patterns::Double(0, 1),
        "High-frequency spectral radius rho_inf of the generalized-alpha step "
        "(structure/generalized_alpha.h): 1 is the trapezoidal rule (no numerical damping, "
        "exact energy balance; the synchronous wall motion needs it); 0.8 leaves the plate's "
        "resolved modes practically undamped and takes a fifth of an unresolved mesh mode's "
        "amplitude every step.");
  P.leave_subsection();

  section = "Coupling";
  P.enter_subsection(section);
  entry("Substeps", "0", Patterns::Integer(0, 100000),
        "n: DEM steps per structure step (H = n dt). 0: coupling::choose_substeps (H <= T_c/20, "
        "the grain-obstacle contact duration, and <= 1/(20 f_max)).");
  entry("Wall motion", "trial-step", Patterns::Selection("lagged|synchronous|predicted|trial-step"),
        "The coupling scheme (coupling/coupled_solver.h): trial-step (the default: grains "
        "first, the wall moves toward the structure's own step under the last load, so it "
        "trails the structure only by the response to the load's change: second order; one "
        "more back-substitution per step), lagged (grains first, the wall follows the FE "
        "surface one interval late: first order), synchronous (structure first, the wall at "
        "the FE surface when the grains' forces are evaluated, velocity-Verlet-type load kicks; "
        "needs Structure/Rho infinity = 1) or predicted (grains first, wall extrapolated to X + "
        "2 u_{j+1} - u_j).");
  entry("Trial load", "quadratic", Patterns::Selection("held|extrapolated|quadratic"),
        "Wall motion = trial-step: the load of the next interval in the trial step, held (the "
        "last interval's), extrapolated linearly from the last two (2 F_j - F_{j-1}: the wall "
        "then trails the structure by O(H^3 d2F/dt2); the staggering mismatch of the work fell by "
        "17-38 x in the sub-cycling test at n = 1-2 and by 3.6 x in the quick canal) or "
        "quadratically from the last three (the default: 3 F_j - 3 F_{j-1} + F_{j-2}; the "
        "mismatch's leading terms at the kinks of the load, each contact's onset and the "
        "hysteretic law's loading-unloading switch, cancel: coupling/coupled_solver.h; in the "
        "quick canal the mismatch went from -9.4 % to +0.9 % of the structure's work).");
  entry("Highest frequency", "0", Patterns::Double(0, 1e9),
        "f_max (Hz) for choose_substeps: H also resolves this frequency with 20 points. 0: only "
        "the contact duration.");
  entry("Start distance", "0.1", Patterns::Double(0, 100),
        "The coupling (mesh wall + structure steps) is switched on when the first bead comes "
        "within this distance (m) upstream of the obstacle's face; before, the plate is at rest "
        "and unloaded and no wall is there (no grain reaches it).");
  entry("Record loads", "false", Patterns::Bool(),
        "Record the interface loads of the coupled case (the vertex impulses of every coupling "
        "interval, coupling/load_recording.h) in <case>/interface_loads.bin, for one-way "
        "replays on other plates (--replay). About 30 B per loaded vertex and interval.");
  P.leave_subsection();

  section = "Response";
  P.enter_subsection(section);
  entry("Flow window distance", "3.75", Patterns::Double(0.1, 1000),
        "D_s / l_o of the centre-line window (Measurements/Window side) where the approaching "
        "flow's h_top, velocity and solid fraction are measured for alpha and Fr (default: the "
        "paper's D_c = 3.75 l_o).");
  entry("Load bin", "0.01", Patterns::Double(1e-6, 10),
        "Width (s) of the time bins in which the interface load is averaged per surface "
        "triangle; the quasi-static reference is the static solve under the mean of the bins in "
        "the steady phase.");
  entry("Rigid reference", "none", Patterns::Selection("none|run|file|only"),
        "none; run: also run the same scene with the rigid obstacle (Rigid obstacle, Rigid "
        "offset; results in <output>/rigid_reference), compared over the rigid case's steady "
        "window; file: read steady_force_N from the drag_study summary.json given below; only: "
        "run the rigid case alone, into <output> (a twin or a member of a rigid ensemble). Gives "
        "rigid_limit_force_rel_diff.");
  entry("Rigid reference summary", "", Patterns::Anything(),
        "Path of a drag_study summary.json (used when Rigid reference = file).");
  entry("Rigid obstacle", "box", Patterns::Selection("box|mesh"),
        "The rigid case's obstacle: box (a dem::Box of the plate's geometry) or mesh (the plate's "
        "own interface surface as a static triangle-mesh wall: the elastic case's wall without "
        "its motion, for rigid-limit studies).");
  entry("Rigid offset", "0", Patterns::Double(-1e-3, 1e-3),
        "Rigid obstacle = mesh: the static mesh displaced by this distance (m) along x (the "
        "flow): a twin of the rigid run, to measure how fast the flow's chaos decorrelates two "
        "histories from a perturbation of a given size (e.g. a stiff plate's nm deflection).");
  P.leave_subsection();

  // the elastic plate's default thickness (drag_study's rigid plate is 2 cm)
  impl_->base.set("Obstacle/Thickness=0.005");
}

Parameters::~Parameters() = default;

void Parameters::apply_preset(const std::string& name) { impl_->base.apply_preset(name); }

void Parameters::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos)
    throw dem::Error("--set '" + assignment + "': expected \"Section/Entry=value\"");
  const std::string path = dealii::Utilities::trim(assignment.substr(0, eq));
  const std::string value = dealii::Utilities::trim(assignment.substr(eq + 1));
  bool own = false;
  for (const char* s : kOwnSections) own = own || path.rfind(s, 0) == 0;
  if (!own) return impl_->base.set(assignment);
  const auto it = impl_->pattern.find(path);
  if (it == impl_->pattern.end()) {
    std::string near;
    const std::string last = path.substr(path.rfind('/') + 1);
    for (const auto& kv : impl_->pattern)
      if (!last.empty() && kv.first.find(last) != std::string::npos) near += " '" + kv.first + "'";
    throw dem::Error("--set: unknown parameter '" + path + "'" +
                     (near.empty() ? std::string(" (see --print-parameters)")
                                   : "; did you mean" + near + "?"));
  }
  auto& P = impl_->base.handler();
  const std::string section = path.substr(0, path.find('/'));
  P.enter_subsection(section);
  try {
    P.set(path.substr(section.size() + 1), value);
  } catch (const std::exception&) {
    P.leave_subsection();
    throw dem::Error("--set: parameter '" + path + "' = '" + value +
                     "' is not allowed; allowed: " + it->second);
  }
  P.leave_subsection();
}

void Parameters::parse_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw dem::Error("--prm: cannot open parameter file '" + path + "'");
  try {
    impl_->base.handler().parse_input(in, path, "", /*skip_undefined=*/false);
  } catch (const std::exception& e) {
    throw dem::Error("parameter file '" + path + "': " + deal_message(e));
  }
}

void Parameters::print(std::ostream& out) const {
  out << "# structural_response parameters; every entry with its documentation and allowed\n"
      << "# values. Use as a --prm file or with --set \"A/B=value\". Obstacle/Thickness is the\n"
      << "# elastic plate's (5 mm here; drag_study's rigid plate default is 2 cm). Time/Deposit\n"
      << "# file: every case of the run starts from that deposit (a drag_study run's or this\n"
      << "# app's checkpoint/deposit.ckpt of the same canal and grains), its obstacle wall\n"
      << "# replaced by the case's (the rigid box, or none where the plate or its mesh is it).\n";
  impl_->base.handler().print_parameters(out, dealii::ParameterHandler::PRM);
}

ResponseParams Parameters::get() const {
  const canal::StudyParams s = impl_->base.get();  // canal::validate and the flow checks
  ResponseParams r;
  r.preset = s.preset;
  r.scene = s.scene;
  r.deposition_min_time = s.deposition_min_time;
  r.deposition_max_time = s.deposition_max_time;
  r.deposition_ke_ratio = s.deposition_ke_ratio;
  r.flow_time = s.flow_time;
  r.sample_interval = s.sample_interval;
  r.profile_interval = s.profile_interval;
  r.moving_average = s.moving_average;
  r.steady_tolerance = s.steady_tolerance;
  r.window_grains = s.window_grains;
  r.profile_dy_grains = s.profile_dy_grains;
  r.phi_dy_grains = s.phi_dy_grains;
  r.profile_height = s.profile_height;
  r.vtk_interval = s.vtk_interval;
  r.progress_seconds = s.progress_seconds;
  r.plots = s.plots;
  r.checkpoint_minutes = s.checkpoint_minutes;
  r.deposit_file = s.deposit_file;
  if (!s.inflow_file.empty())
    throw dem::Error("Time/Inflow file = '" + s.inflow_file + "' is not allowed in "
                     "structural_response (a replayed inflow is drag_study's short canal); leave "
                     "it empty");
  if (s.inflow_record_distance > 0)
    throw dem::Error("Measurements/Inflow record distance = " + std::to_string(s.inflow_record_distance) +
                     " is not allowed in structural_response (drag_study records inflows); "
                     "allowed: 0");

  auto& P = impl_->base.handler();
  P.enter_subsection("Structure");
  r.material_name = P.get("Material");
  auto& sp = r.structure;
  if (r.material_name == "custom")
    sp.material = {P.get_double("Young's modulus"), P.get_double("Poisson ratio"),
                   P.get_double("Density")};
  else
    sp.material = material_preset(r.material_name);
  r.yield_strength = P.get_double("Yield strength");
  if (r.yield_strength == 0) r.yield_strength = preset_yield_strength(r.material_name);
  sp.fe_degree = unsigned(P.get_integer("FE degree"));
  sp.refinement = unsigned(P.get_integer("Refinement"));
  sp.rayleigh_mass = P.get_double("Rayleigh mass");
  sp.rayleigh_stiffness = P.get_double("Rayleigh stiffness");
  r.damping_ratio = P.get_double("Damping ratio");
  sp.rho_infinity = P.get_double("Rho infinity");
  if (sp.rayleigh_stiffness > 0 && r.damping_ratio > 0)
    throw dem::Error("inconsistent parameters: Structure/Rayleigh stiffness = " +
                     str(sp.rayleigh_stiffness) + " s and Structure/Damping ratio = " +
                     str(r.damping_ratio) + " both set the stiffness-proportional damping; set "
                     "one of them to 0");
  P.leave_subsection();
  P.enter_subsection("Coupling");
  r.substeps = int(P.get_integer("Substeps"));
  const std::string motion = P.get("Wall motion");
  r.motion = motion == "synchronous"  ? coupling::WallMotion::synchronous
             : motion == "predicted"  ? coupling::WallMotion::predicted
             : motion == "trial-step" ? coupling::WallMotion::trial_step
                                      : coupling::WallMotion::lagged;
  const std::string trial_load = P.get("Trial load");
  r.trial_load_order = trial_load == "quadratic" ? 2 : trial_load == "extrapolated" ? 1 : 0;
  r.f_max = P.get_double("Highest frequency");
  r.start_distance = P.get_double("Start distance");
  r.record_loads = P.get_bool("Record loads");
  P.leave_subsection();
  P.enter_subsection("Response");
  r.window_ds_over_lo = P.get_double("Flow window distance");
  r.load_bin = P.get_double("Load bin");
  const std::string rr = P.get("Rigid reference");
  r.rigid = rr == "run"    ? RigidReference::run
            : rr == "file" ? RigidReference::file
            : rr == "only" ? RigidReference::only
                           : RigidReference::none;
  r.rigid_summary = P.get("Rigid reference summary");
  r.rigid_mesh = P.get("Rigid obstacle") == "mesh";
  r.rigid_offset = P.get_double("Rigid offset");
  P.leave_subsection();

  set_plate_geometry(r);

  // --- cross-checks, each naming the entries involved
  auto fail = [](const std::string& m) { throw dem::Error("inconsistent parameters: " + m); };
  const auto& c = r.scene;
  if (r.motion == coupling::WallMotion::synchronous && r.structure.rho_infinity != 1.0)
    fail("Coupling/Wall motion = synchronous needs the trapezoidal rule's split step, but "
         "Structure/Rho infinity = " + str(r.structure.rho_infinity) + "; set Rho infinity = 1 "
         "or Wall motion = lagged | predicted");
  if (c.obstacle_shape != "frontal")
    fail("Obstacle/Shape = '" + c.obstacle_shape +
         "': the elastic obstacle is a frontal plate (45deg is not supported by this app)");
  if (!c.obstacle)
    fail("Obstacle/Present = false: the structural response needs the obstacle");
  const double side = r.window_grains * 2 * c.radius;
  if (r.window_ds_over_lo * c.l_o + 0.5 * side > c.flow_length - c.face_from_end)
    fail("Response/Flow window distance = " + str(r.window_ds_over_lo) + " l_o (l_o = " +
         str(c.l_o) + " m, half window " + str(0.5 * side) +
         " m) reaches past the gate: Canal/Flow zone length minus Obstacle/Distance from canal "
         "end is " + str(c.flow_length - c.face_from_end) + " m");
  if (r.window_ds_over_lo * c.l_o - 0.5 * side < 0)
    fail("Response/Flow window distance = " + str(r.window_ds_over_lo) +
         " l_o: the window overlaps the obstacle (its half side is " + str(0.5 * side) + " m)");
  if (r.rigid == RigidReference::file) {
    if (r.rigid_summary.empty())
      fail("Response/Rigid reference = file needs Response/Rigid reference summary (a "
           "drag_study summary.json)");
    if (!std::filesystem::exists(r.rigid_summary))
      fail("Response/Rigid reference summary = '" + r.rigid_summary + "' does not exist");
  }
  if (r.load_bin < r.sample_interval)
    fail("Response/Load bin = " + str(r.load_bin) + " s is below Measurements/Sample interval = " +
         str(r.sample_interval) + " s");
  try {
    structure::validate(sp);
  } catch (const std::invalid_argument& e) {
    throw dem::Error(std::string("Structure: ") + e.what());
  }
  return r;
}

void set_plate_geometry(ResponseParams& r) {
  auto& g = r.structure.geometry;
  const auto& c = r.scene;
  g.thickness = c.thickness;
  g.height = c.h_o;
  g.width = c.l_o;
  g.x_front = c.tank_length + c.flow_length - c.face_from_end;  // canal::CanalGeometry::face_x
  g.base_y = 0;
  g.z_centre = 0.5 * c.width;
  g.yaw_degrees = 0;
  if (r.damping_ratio > 0) {
    const auto& m = r.structure.material;
    r.structure.rayleigh_stiffness =
        2 * r.damping_ratio /
        cantilever_first_frequency(m.youngs_modulus, m.density, g.thickness, g.height);
  }
}

double cantilever_first_frequency(double E, double rho, double t, double h) {
  return 1.8751 * 1.8751 * std::sqrt(E * t * t / (12 * rho)) / (h * h);
}

}  // namespace structural_response

#pragma once
// The scenario: every input of one run, as plain aggregates with the defaults of model.md.
//
// Each aggregate lists its fields once, in `Visit`, with the YAML key, the bounds a value must
// satisfy and a one-line description. Loading, validation, `--set` overrides and printing of the
// resolved scenario all walk that one list, so a key cannot exist in one of them and not the
// others. Units are SI throughout (s, m, W, K, mol, J); the description names them.
//
// The bounds of physical inputs (lamp power and height, material constants, temperatures) are
// the range the model is meant for, wide around the defaults, so that a typo (1e300 W) is an
// error rather than a run whose solver fails on every step.
//
// Cross-field rules (control_dt a multiple of plant_dt, x_start < x_end, sorted tables, FTCS
// stability, open-loop values within the actuator's limits, the run's cost) live in
// `ValidateScenario`.

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace curesim::config {

// Admissible interval of a number; open or closed at each end.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
};
inline constexpr Bounds Any() { return {}; }
inline constexpr Bounds Positive() { return {0.0, std::numeric_limits<double>::infinity(), true}; }
inline constexpr Bounds NonNegative() { return {0.0, std::numeric_limits<double>::infinity()}; }
inline constexpr Bounds Closed(double lo, double hi) { return {lo, hi}; }
inline constexpr Bounds OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }

// A piecewise-linear profile over x, or a constant when `x` is empty and `values` has one entry,
// or a map over the panel when `y` is not empty: `values` then holds y.size() rows of x.size()
// values (row-major, row i at y[i]), interpolated bilinearly. Written in YAML as a number, as a
// table `{x: [...], <value_key>: [...]}` or as a map `{x: [...], y: [...], <value_key>: [[...],
// ...]}`.
struct Profile {
  std::vector<double> x;
  std::vector<double> values;
  std::vector<double> y = {};
};

// The panel's extent, which an absorption image (`target.absorption.image`) is laid over.
struct PanelExtent {
  double length_m = 0.0;
  double width_m = 0.0;
};

struct TimeConfig {
  double t_end = 12.0;       // s, the run stops here at the latest
  double plant_dt = 0.01;    // s, plant integration step
  double control_dt = 0.05;  // s, camera, estimator and controller period

  template <class V>
  void Visit(V& v) {
    v.Number("t_end", t_end, Positive(), "s: latest end of the run");
    v.Number("plant_dt", plant_dt, Positive(), "s: plant integration step");
    v.Number("control_dt", control_dt, Positive(), "s: camera, estimator and controller period");
  }
};

// The panel: `cells` along x (the scan direction) by `cells_across` along y. One cell across is
// the strip of the 1-D model, lying under the lamp's path; more make a 2-D panel whose fields are
// stored row by row (cell (i, j) at index i * cells + j, row i at y_i).
struct TargetConfig {
  double length = 1.4;                // m, panel length L along x
  int cells = 140;                    // N_x, x_j at cell centres
  double width = 0.01;                // m, panel width W along y
  int cells_across = 1;               // N_y, y_i at cell centres
  Profile absorption{{}, {1.0}, {}};  // eta(x) or eta(x, y), dimensionless

  template <class V>
  void Visit(V& v) {
    v.Number("length", length, OpenClosed(0.0, 100.0), "m: panel length L along x");
    v.Integer("cells", cells, 2, 100000, "number of cells N along x (x_j at cell centres)");
    v.Number("width", width, OpenClosed(0.0, 100.0),
             "m: panel width W along y; with one cell across, the strip under the lamp's path");
    v.Integer("cells_across", cells_across, 1, 100000,
              "number of cells across, along y (y_i at cell centres); 1: a strip (1-D)");
    v.ProfileField("absorption", "eta", absorption, Positive(),
                   "UV absorption: a number, a table {x, eta} (uniform across), a map {x, y, "
                   "eta: rows over x, one per y} or an image {image: FILE.csv}",
                   PanelExtent{length, width});
  }
};

struct MaterialConfig {
  double kp_over_sqrt_kt = 0.186;      // (m^3/(mol s))^0.5
  double quantum_yield = 0.6;          // phi_q, initiation quantum yield
  double absorptivity = 10.0;          // eps, m^2/mol (napierian)
  double photoinitiator = 85.0;        // P0, mol/m^3
  double monomer_initial = 5000.0;     // M_init, mol/m^3
  double enthalpy = 8.0e4;             // dH, J/mol
  double heat_capacity = 5.96e7;       // rho_c, J/(m^3 K)
  double conductivity = 800.0;         // lambda, W/(m K)
  double heat_loss = 4.0e5;            // h, W/(m^3 K)
  double ambient_temperature = 298.0;  // T_inf, K
  double initial_temperature = 298.0;  // T(x, 0), K
  bool bleaching = true;               // photoinitiator bleaching factor exp(-phi_q eps D / 2)

  template <class V>
  void Visit(V& v) {
    v.Number("kp_over_sqrt_kt", kp_over_sqrt_kt, OpenClosed(0.0, 100.0),
             "(m^3/(mol s))^0.5: k_p / sqrt(k_t)");
    v.Number("quantum_yield", quantum_yield, OpenClosed(0.0, 1.0),
             "phi_q: quantum yield of initiation");
    v.Number("absorptivity", absorptivity, OpenClosed(0.0, 1.0e5),
             "m^2/mol: molar absorptivity eps (napierian)");
    v.Number("photoinitiator", photoinitiator, OpenClosed(0.0, 1.0e4),
             "mol/m^3: initial photoinitiator P0");
    v.Number("monomer_initial", monomer_initial, OpenClosed(0.0, 1.0e5),
             "mol/m^3: initial C=C concentration");
    v.Number("enthalpy", enthalpy, Closed(0.0, 1.0e6), "J/mol: polymerisation enthalpy dH");
    v.Number("heat_capacity", heat_capacity, OpenClosed(0.0, 1.0e9),
             "J/(m^3 K): volumetric heat capacity rho*c");
    v.Number("conductivity", conductivity, Closed(0.0, 1.0e6),
             "W/(m K): conductivity lambda along x");
    v.Number("heat_loss", heat_loss, Closed(0.0, 1.0e8),
             "W/(m^3 K): convective loss coefficient h");
    v.Number("ambient_temperature", ambient_temperature, Closed(100.0, 1000.0), "K: ambient T_inf");
    v.Number("initial_temperature", initial_temperature, Closed(100.0, 1000.0),
             "K: initial film temperature");
    v.Boolean("bleaching", bleaching, "photoinitiator bleaching on or off");
  }
};

struct SourceConfig {
  double distance = 0.05;        // d0, m
  double power_max = 300.0;      // phi_max, W
  double wavelength = 365.0e-9;  // m

  template <class V>
  void Visit(V& v) {
    v.Number("distance", distance, Closed(1.0e-3, 10.0), "m: source height d0 above the film");
    v.Number("power_max", power_max, OpenClosed(0.0, 1.0e4), "W: maximum radiant power phi_max");
    v.Number("wavelength", wavelength, Closed(100e-9, 1e-6), "m: UV wavelength");
  }
};

// What the estimator and the controller believe the material and the source to be. The scenario's
// `material` and `source` are the truth, which the plant and the camera use; `model:` has the same
// keys, and every key it omits equals the truth's (the reader copies the truth in before it reads
// the section, see `Scenario::Visit`). Code that edits `material` or `source` of a scenario in
// memory edits the truth alone: set `model` too (`ModelFromTruth`) for an exact model.
struct ModelConfig {
  MaterialConfig material;
  SourceConfig source;

  template <class V>
  void Visit(V& v) {
    v.Section("material", material);
    v.Section("source", source);
  }
};

// The raster (boustrophedon) path over the panel (plant/raster_path.hpp): passes along x between
// x_start and x_end at the y of each pass, alternating direction, joined by turns across at a set
// speed and power. The passes are `count` from `first` at `spacing`, or the list `y`; neither
// given: one pass along the panel's centre line y = W / 2 (the 1-D scan).
struct PathConfig {
  double first = 0.0;       // m, y of the first pass (with count)
  double spacing = 0.0;     // m, y distance between passes (with count)
  int count = 0;            // passes; 0: the list y, or the centre line
  std::vector<double> y;    // m, y of each pass (instead of first, spacing, count)
  double turn_speed = 0.1;  // m/s, speed of the move across between passes
  double turn_power = 0.0;  // W, lamp power during a turn

  template <class V>
  void Visit(V& v) {
    v.Number("first", first, NonNegative(), "m: y of the first pass (with count)");
    v.Number("spacing", spacing, Any(), "m: y distance from each pass to the next (with count)");
    v.Integer("count", count, 0, 10000,
              "number of passes from first at spacing; 0: the list y, or one pass at W / 2");
    v.Vector("y", y, NonNegative(), "m: y of each pass, in order (instead of count)");
    v.Number("turn_speed", turn_speed, Positive(), "m/s: speed of the move across between passes");
    v.Number("turn_power", turn_power, NonNegative(),
             "W: lamp power during a turn; a pass ends at its end once the power is at most this");
  }
};

struct ActuatorConfig {
  double x_start = 0.2;         // m, scan start (source starts here, at rest, power off)
  double x_end = 1.2;           // m, scan end
  double velocity_max = 0.2;    // m/s
  double velocity_min = 0.0;    // m/s (forward scan)
  double power_slew_max = 0.2;  // fraction of power_max per control step
  PathConfig path;

  template <class V>
  void Visit(V& v) {
    v.Number("x_start", x_start, NonNegative(), "m: scan start; the source starts here at rest");
    v.Number("x_end", x_end, Positive(), "m: scan end");
    v.Number("velocity_max", velocity_max, Positive(), "m/s: maximum speed along the path");
    v.Number("velocity_min", velocity_min, NonNegative(), "m/s: minimum speed along the path");
    v.Number("power_slew_max", power_slew_max, OpenClosed(0.0, 1.0),
             "fraction of power_max the power may change per control step");
    v.Section("path", path);
  }
};

struct SetpointConfig {
  double cure = 0.6;    // target conversion alpha
  double margin = 0.0;  // m, the cure metrics leave out this much of the scanned area's edges

  template <class V>
  void Visit(V& v) {
    v.Number("cure", cure, Closed(0.0, 0.99), "target cure conversion alpha");
    v.Number("margin", margin, NonNegative(),
             "m: the cure metrics are over the scanned area this far in from its edges (x_start, "
             "x_end, and on a panel the first and last pass)");
  }
};

struct SensorConfig {
  double noise_std = 0.1;  // K, IR camera white noise per cell and frame

  template <class V>
  void Visit(V& v) {
    v.Number("noise_std", noise_std, Closed(0.0, 100.0), "K: IR camera noise std");
  }
};

enum class EstimatorType { kPerfect, kDekf };

// Dual extended Kalman filter (docs/estimator.md). Random-walk intensities are per sqrt(second),
// so a process-noise variance over an interval dt is std^2 dt.
struct DekfConfig {
  double monomer_noise_std = 1.0e-4;          // 1/sqrt(s), random walk of m = M/M_init
  double temperature_noise_std = 0.005;       // K/sqrt(s), random walk of T (model error)
  double absorption_noise_std = 0.003;        // 1/sqrt(s), random walk of eta while it is updated
  double measurement_noise_std = 0.1;         // K, camera noise the filter assumes
  double absorption_initial_std = 0.3;        // std of each cell's own part of the initial eta
  double absorption_common_std = 0.0;         // std of the part all cells share; 0: none
  double initial_temperature_spread = 0.02;   // K, std of T(x, 0) about its mean over the panel
  double absorption_variation_weight = 50.0;  // lambda of the TV prior on ln eta between neighbours
  double freeze_irradiance = 1.0e-4;          // fraction of the full-power peak irradiance
  double absorption_min = 0.05;               // eta estimates are kept in [min, max]
  double absorption_max = 5.0;
  double thermal_gain_initial_std = 0.0;  // relative std of the prior on G; 0: G known (model's)
  bool conduction = true;                 // neighbours' estimated T as a known conduction input
  double cell_size = 0.01;  // m, the filter's cells: the plant's in groups (DekfCellGroup)

  template <class V>
  void Visit(V& v) {
    v.Number("monomer_noise_std", monomer_noise_std, NonNegative(),
             "1/sqrt(s): random-walk std of the normalised monomer");
    v.Number("temperature_noise_std", temperature_noise_std, NonNegative(),
             "K/sqrt(s): random-walk std of the temperature");
    v.Number("absorption_noise_std", absorption_noise_std, NonNegative(),
             "1/sqrt(s): random-walk std of eta while it is updated");
    v.Number("measurement_noise_std", measurement_noise_std, Positive(),
             "K: camera noise std assumed by the filter");
    v.Number("absorption_initial_std", absorption_initial_std, Positive(),
             "std of the initial absorption estimate eta = 1");
    v.Number("absorption_common_std", absorption_common_std, NonNegative(),
             "std of the initial absorption's part shared by all cells (a panel that absorbs "
             "less or more all over); 0: the cells' eta independent");
    v.Number("initial_temperature_spread", initial_temperature_spread, NonNegative(),
             "K: std of the initial film temperature about its mean over the panel");
    v.Number("absorption_variation_weight", absorption_variation_weight, NonNegative(),
             "weight of the total-variation prior on ln(eta) between neighbouring cells; "
             "0: cells independent");
    v.Number("freeze_irradiance", freeze_irradiance, Closed(0.0, 1.0),
             "fraction of the full-power peak irradiance below which eta is frozen");
    v.Number("absorption_min", absorption_min, OpenClosed(0.0, 1.0),
             "lower bound of the eta estimate");
    v.Number("absorption_max", absorption_max, Bounds{1.0, Positive().hi},
             "upper bound of the eta estimate");
    v.Number("thermal_gain_initial_std", thermal_gain_initial_std, Closed(0.0, 1.0),
             "std of the prior on the thermal gain G = dH M_init / rho_c, relative to the "
             "model's; 0: G is the model's, not estimated");
    v.Boolean("conduction", conduction,
              "model conduction with the neighbours' estimated temperatures as a known input");
    v.Number("cell_size", cell_size, Positive(),
             "m: size of the filter's cells, each a group of round(cell_size / dx) >= 1 plant "
             "cells (their pixels averaged)");
  }
};

struct EstimatorConfig {
  EstimatorType type = EstimatorType::kPerfect;
  DekfConfig dekf;

  template <class V>
  void Visit(V& v) {
    v.Choice("type", type, {{"perfect", EstimatorType::kPerfect}, {"dekf", EstimatorType::kDekf}},
             "perfect: the controller reads the plant truth; dekf: dual EKF on the IR camera");
    v.Section("dekf", dekf);
  }
};

enum class ControllerType { kOpenLoop, kMpc, kRuleBased, kOracle };

struct HorizonConfig {
  int prediction = 8;  // H_p, control steps
  int control = 6;     // H_u, control steps

  template <class V>
  void Visit(V& v) {
    v.Integer("prediction", prediction, 1, 200, "H_p: prediction horizon in control steps");
    v.Integer("control", control, 1, 200, "H_u: control horizon in control steps");
  }
};

// Open-loop schedule: piecewise linear in time; empty means constant `velocity` and `power`.
struct ScheduleConfig {
  std::vector<double> t;         // s, sorted
  std::vector<double> velocity;  // m/s
  std::vector<double> power;     // W

  template <class V>
  void Visit(V& v) {
    v.Vector("t", t, NonNegative(), "s: schedule times (sorted)");
    v.Vector("velocity", velocity, NonNegative(), "m/s: velocity at each schedule time");
    v.Vector("power", power, NonNegative(), "W: power at each schedule time");
  }
};

// MPC (docs/mpc.md, sections 8-10). `tracking` follows a whole-scan plan; `paper` is the paper's
// Eqs. 27-29 taken literally (constant set point, Q on the footprint), kept to show that it fails.
enum class MpcFormulation { kTracking, kPaper };

// The whole-scan plan of the tracking formulation (docs/mpc.md section 8), re-fitted every step.
struct MpcPlanConfig {
  double node_spacing = 0.02;  // m, segments of the planned delivery density
  double smoothing = 1.0e-1;   // weight of the density's first differences (relative)

  template <class V>
  void Visit(V& v) {
    v.Number("node_spacing", node_spacing, Closed(0.002, 0.2),
             "m: length of the plan's constant-density segments");
    v.Number("smoothing", smoothing, NonNegative(),
             "weight of the squared density differences, relative to the fit");
  }
};

// NLopt SLSQP settings of the MPC's QP (control/qp_solver.hpp).
struct MpcSolverConfig {
  int max_iterations = 200;    // SLSQP objective evaluations and active-set iterations
  double tolerance = 1.0e-10;  // relative step tolerance (xtol_rel); ftol_rel is 1e-2 of it

  template <class V>
  void Visit(V& v) {
    v.Integer("max_iterations", max_iterations, 1, 100000,
              "cap on the QP solver's iterations (active set, SLSQP evaluations)");
    v.Number("tolerance", tolerance, Positive(), "relative step tolerance of SLSQP");
  }
};

struct MpcConfig {
  MpcFormulation formulation = MpcFormulation::kTracking;
  double half_width = 0.0;         // m, triangle half width w; 0: area matched, pi d0
  double state_weight = 1.0;       // q on the predicted cure error, per cell and step
  double under_cure_weight = 3.0;  // factor on q behind the source where under-cure is predicted
  double power_increment_weight = 1.0e-3;     // on (du_m / u_max)^2
  double position_increment_weight = 1.0e-1;  // on (dx_a / (v_max dt_c))^2
  double progress_reward = 1.0e-4;            // per (v_max dt_c) of position at the end of H_u
  double power_floor = 0.2;                   // fraction of u_max: floor of the linearisation point
  double need_correction = 1.0;  // share of the plan's misfit asked of the horizon, [0, 1]
  MpcPlanConfig plan;
  MpcSolverConfig solver;

  template <class V>
  void Visit(V& v) {
    v.Choice("formulation", formulation,
             {{"tracking", MpcFormulation::kTracking}, {"paper", MpcFormulation::kPaper}},
             "tracking: reference from a whole-scan plan; paper: constant set point (fails)");
    v.Number("half_width", half_width, NonNegative(),
             "m: triangle half width w; 0 for the area-matched pi * source.distance");
    v.Number("state_weight", state_weight, Positive(), "q: weight of the predicted cure error");
    v.Number("under_cure_weight", under_cure_weight, Bounds{1.0, 1.0e6},
             "factor on q for predicted under-cure behind the source (tracking)");
    v.Number("power_increment_weight", power_increment_weight, NonNegative(),
             "weight of (du_m / u_max)^2 per step (tracking: of the deviation from the plan)");
    v.Number("position_increment_weight", position_increment_weight, NonNegative(),
             "weight of (dx_a / (v_max control_dt))^2 per step (tracking: deviation from plan)");
    v.Number("progress_reward", progress_reward, NonNegative(),
             "reward per v_max * control_dt of position at the end of the control horizon");
    v.Number("power_floor", power_floor, Closed(0.0, 1.0),
             "fraction of u_max: floor of the power linearisation point (tracking)");
    v.Number("need_correction", need_correction, Closed(0.0, 1.0),
             "share of each cell's need that the plan misses asked of the horizon (tracking)");
    v.Section("plan", plan);
    v.Section("solver", solver);
  }
};

// The coordinated rule-based controller (docs/rule-based.md): velocity and power from the
// exposure the cells around the source still need.
struct RuleBasedConfig {
  double lookahead = 0.1;    // m ahead of the source: the cells the pass must serve
  double lookbehind = 0.05;  // m behind it: the cells whose shortfall slows the source

  template <class V>
  void Visit(V& v) {
    v.Number("lookahead", lookahead, Closed(0.0, 1.0),
             "m: the cells from the source to this far ahead must each get what they need");
    v.Number("lookbehind", lookbehind, Closed(0.0, 1.0),
             "m: so must the cells this far behind the source (their shortfall slows it)");
  }
};

// The oracle (docs/oracle.md): the schedule of the whole scan optimised before the run on the
// truth, then played open loop; the bound other controllers are measured against.
struct OracleConfig {
  double node_spacing = 0.2;  // s between the schedule's nodes (whole control steps, at least one)
  double time_weight = 2.0e-6;  // per s of process time, against the mean squared cure deviation
  int max_evaluations = 2000;   // of the final optimisation
  double tolerance = 1.0e-8;    // relative cost tolerance of SLSQP (ftol_rel)
  double process_time = 0.0;    // s; > 0 fixes the number of control steps instead of the search

  template <class V>
  void Visit(V& v) {
    v.Number("node_spacing", node_spacing, Closed(1.0e-3, 10.0),
             "s: time between the schedule's nodes, rounded to whole control steps (>= 1)");
    v.Number("time_weight", time_weight, NonNegative(),
             "weight per s of process time against the mean squared final-cure deviation");
    v.Integer("max_evaluations", max_evaluations, 1, 1000000,
              "cap on SLSQP's cost evaluations in the final optimisation (at the chosen K)");
    v.Number("tolerance", tolerance, Positive(), "relative cost tolerance of SLSQP (ftol_rel)");
    v.Number("process_time", process_time, NonNegative(),
             "s: 0 searches the process time (time_weight); > 0 fixes it (whole control steps, "
             "within what the limits allow)");
  }
};

struct ControllerConfig {
  ControllerType type = ControllerType::kOpenLoop;
  HorizonConfig horizon;
  double velocity = 0.2;  // m/s, open loop
  double power = 300.0;   // W, open loop
  ScheduleConfig schedule;
  MpcConfig mpc;
  RuleBasedConfig rule_based;
  OracleConfig oracle;

  template <class V>
  void Visit(V& v) {
    v.Choice("type", type,
             {{"open_loop", ControllerType::kOpenLoop},
              {"mpc", ControllerType::kMpc},
              {"rule_based", ControllerType::kRuleBased},
              {"oracle", ControllerType::kOracle}},
             "open_loop: constant (or scheduled) velocity and power; mpc: model predictive; "
             "rule_based: coordinated rules on the estimate; oracle: the schedule optimised on "
             "the truth before the run");
    v.Section("horizon", horizon);
    v.Number("velocity", velocity, NonNegative(), "m/s: open-loop scan velocity");
    v.Number("power", power, NonNegative(), "W: open-loop power");
    v.Section("schedule", schedule);
    v.Section("mpc", mpc);
    v.Section("rule_based", rule_based);
    v.Section("oracle", oracle);
  }
};

// What the run file holds (the layout table, io/run_file_layout.hpp, says it per item): `full`
// every history; `final` the last record of each (time, x) history, as datasets over x, with
// the per-step histories (actuator, controller, thermal gain), metrics, input and provenance;
// `metrics` the metrics, input and provenance alone.
enum class OutputLevel { kFull, kFinal, kMetrics };
// The element type of the camera frames (/sensor/temperature, /sensor/final_temperature).
enum class FramePrecision { kFloat64, kFloat32 };

struct OutputConfig {
  std::string path;  // empty: results/<name>.h5
  OutputLevel level = OutputLevel::kFull;
  FramePrecision frames = FramePrecision::kFloat64;
  int frame_interval = 1;  // the (time, x) fields keep every k-th control step and the last

  template <class V>
  void Visit(V& v) {
    v.String("path", path, "HDF5 output file (default results/<name>.h5)");
    v.Choice("level", level,
             {{"full", OutputLevel::kFull},
              {"final", OutputLevel::kFinal},
              {"metrics", OutputLevel::kMetrics}},
             "full: every history; final: last records, per-step histories, metrics; metrics: "
             "metrics, input and provenance only");
    v.Choice("frames", frames,
             {{"float64", FramePrecision::kFloat64}, {"float32", FramePrecision::kFloat32}},
             "element type of the stored camera frames");
    v.Integer("frame_interval", frame_interval, 1, 1000000,
              "record the (time, [y,] x) fields every k-th control step and the last (full "
              "level), on their own time axis /frame_time when k > 1");
  }
};

struct Scenario {
  std::string name = "scenario";
  std::int64_t seed = 1;
  TimeConfig time;
  TargetConfig target;
  MaterialConfig material;
  SourceConfig source;
  ModelConfig model;
  ActuatorConfig actuator;
  SetpointConfig setpoint;
  SensorConfig sensor;
  EstimatorConfig estimator;
  ControllerConfig controller;
  OutputConfig output;

  template <class V>
  void Visit(V& v) {
    v.String("name", name, "free text, copied into the output");
    v.Seed("seed", seed, "camera-noise seed; same seed, same output");
    v.Section("time", time);
    v.Section("target", target);
    v.Section("material", material);
    v.Section("source", source);
    // Read after the truth: a reader starts the model from material and source.
    v.ModelSection("model", model, material, source);
    v.Section("actuator", actuator);
    v.Section("setpoint", setpoint);
    v.Section("sensor", sensor);
    v.Section("estimator", estimator);
    v.Section("controller", controller);
    v.Section("output", output);
  }
};

// `model` set equal to the truth (material and source).
void ModelFromTruth(Scenario& scenario);

// The scenario as the estimator and the controller see it: `material` and `source` replaced by the
// model's. The plant, the camera, the actuator's limits and the metrics take the scenario itself.
Scenario BeliefOf(const Scenario& scenario);

// A value of the model that differs from the truth's: its dotted key (`model.material.enthalpy`)
// and both values as text.
struct ModelError {
  std::string key;
  std::string model;
  std::string truth;
};
// Every such value, in `Visit` order; empty for an exact model.
std::vector<ModelError> ModelErrors(const Scenario& scenario);

// A broken rule, named by the dotted key it concerns (`actuator.x_end`).
struct ConfigIssue {
  std::string key_path;
  std::string message;
};

// Cross-field rules the per-field bounds cannot express. Empty when the scenario is consistent.
std::vector<ConfigIssue> ValidateScenario(const Scenario& scenario);

// The y of each pass of the raster path (plant/raster_path.hpp): actuator.path's `count` from
// `first` at `spacing`, its list `y`, or (neither given) the panel's centre line, target.width / 2.
std::vector<double> PassPositions(const Scenario& scenario);

// The output path: `output.path`, or results/<name>.h5 when empty.
std::string ResolvedOutputPath(const Scenario& scenario);

// The closed loop's counts (loop::RunClosedLoop), in 64 bits and saturating at the int64 range,
// so that the loop and the cost estimate below agree and neither can overflow:
// the last control step floor(t_end / control_dt + 1e-9) (records 0..last), and the plant steps
// per control step round(control_dt / plant_dt), at least 1.
std::int64_t LastControlStep(const Scenario& scenario);
std::int64_t PlantSubsteps(const Scenario& scenario);
// Whole substeps of `step_s` in one `period_s`: round(period_s / step_s), at least 1, saturating
// (PlantSubsteps is this for control_dt and plant_dt; the DEKF takes it for a frame's interval).
std::int64_t SubstepsPerPeriod(double period_s, double step_s);

// What a run costs at most (the source never reaching x_end, so the run lasts t_end), from the
// scenario alone. Doubles: the counts of a bad scenario exceed every integer type.
struct RunCost {
  double records = 0.0;           // K, control steps recorded: LastControlStep + 1
  double substeps = 0.0;          // plant steps per control step
  double plant_cell_steps = 0.0;  // (K - 1) * substeps * N: cell updates of the plant
  double history_bytes = 0.0;     // what loop::HistoryRecorder holds after the last record
};
RunCost EstimateRunCost(const Scenario& scenario);

// What loop::HistoryRecorder keeps per record: K x N arrays of doubles (plant cure and
// temperature, camera frame, estimated cure and absorption and their two std), and per-step
// scalars (time, position, velocity, power, thermal gain and its std, solve time, cost; status
// and iterations as int; on a panel with cells across also the source's y and the arc length).
// N counts every cell of a panel.
inline constexpr double kHistoryArraysPerRecord = 7.0;
inline constexpr double kHistoryScalarBytesPerRecord = 8.0 * 8.0 + 2.0 * 4.0;
inline constexpr double kHistoryPanelScalarBytesPerRecord = 2.0 * 8.0;

// The budgets ValidateScenario holds a run to (README, "Scenario files"). Far above the shipped
// scenarios (1.9 MB of history, 1.7e5 cell updates) and the heaviest runs the tests make (0.94
// GB), they refuse a run that would exhaust a machine's memory or run for days before it starts.
inline constexpr double kMaxHistoryBytes = 4.0e9;
inline constexpr double kMaxSubstepsPerControlStep = 1.0e6;
inline constexpr double kMaxPlantCellSteps = 1.0e12;

// How many plant cells make one DEKF cell: round(estimator.dekf.cell_size / dx), at least 1
// (ValidateScenario requires it to divide target.cells when the estimator is the DEKF).
int DekfCellGroup(const Scenario& scenario);
// The same across on a panel: round(estimator.dekf.cell_size / dy), at least 1 (it must divide
// target.cells_across); 1 on a strip.
int DekfCellGroupAcross(const Scenario& scenario);

}  // namespace curesim::config

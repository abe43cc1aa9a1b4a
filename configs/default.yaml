# curesim defaults: every key of a scenario with its default value (docs model.md, sections 1-2).
# A scenario file gives only the keys it changes; every omitted key takes the value below.
# Units are SI throughout. Ranges in brackets are checked when the file is read.
#
# Budgets (README, "Scenario files"): a run is refused before it starts when, lasting its whole
# t_end, its history would hold more than 4e9 bytes (7 arrays of 8-byte numbers per control step and
# cell), when plant_dt gives more than 1e6 plant steps per control step, or when the plant would
# make more than 1e12 cell updates (plant steps x cells).
name: scenario                  # free text, copied into the output
seed: 1                         # camera-noise seed (integer >= 0); same seed, same output
time:
  t_end: 12.0                   # s, latest end of the run (within the budgets above)
  plant_dt: 0.01                # s, plant integration step (FTCS; within the budgets above)
  control_dt: 0.05              # s, camera, estimator and controller period; a multiple of plant_dt
target:
  length: 1.4                   # m, panel length L along x (the scan direction), in (0, 100]
  cells: 140                    # number of cells N along x; x_j at cell centres
  width: 0.01                   # m, panel width W along y, in (0, 100]; with one cell across, the
                                #   strip of the 1-D model, under the lamp's path
  cells_across: 1               # number of cells along y; y_i at cell centres; 1: a strip (1-D)
  absorption: 1.0               # eta [-]: a number, a table {x: [m ...], eta: [- ...]} (the same
                                #   on every row), or a map {x: [m ...], y: [m ...], eta: [[- ...],
                                #   ...]} of one row over x per y, interpolated bilinearly, or an
                                #   image {image: eta.csv}: one CSV row per line from y = 0 up, or
                                #   {image: eta.h5, dataset: /plant/absorption}, a (y, x) dataset
material:
  kp_over_sqrt_kt: 0.186        # (m^3/(mol s))^0.5, k_p / sqrt(k_t), in (0, 100]
  quantum_yield: 0.6            # [-], phi_q, quantum yield of initiation, in (0, 1]
  absorptivity: 10.0            # m^2/mol, molar absorptivity eps (napierian), in (0, 1e5]
  photoinitiator: 85.0          # mol/m^3, initial photoinitiator P0, in (0, 1e4]
  monomer_initial: 5000.0       # mol/m^3, initial C=C concentration M_init, in (0, 1e5]
  enthalpy: 8.0e4               # J/mol, polymerisation enthalpy dH, in [0, 1e6]
  heat_capacity: 5.96e7         # J/(m^3 K), volumetric heat capacity rho*c (film + steel), (0, 1e9]
  conductivity: 800.0           # W/(m K), conductivity lambda along x (same lumping), [0, 1e6]
  heat_loss: 4.0e5              # W/(m^3 K), convective loss coefficient h, in [0, 1e8]
  ambient_temperature: 298.0    # K, ambient T_inf, in [100, 1000]
  initial_temperature: 298.0    # K, film temperature T(x, 0), in [100, 1000]
  bleaching: true               # true or false: photoinitiator bleaching exp(-phi_q eps D / 2)
source:
  distance: 0.05                # m, source height d0 above the film, in [0.001, 10]
  power_max: 300.0              # W, maximum radiant power phi_max, in (0, 1e4]
  wavelength: 365.0e-9          # m, UV wavelength
model:                          # what the estimator and the controller believe: the keys of material
                                #   and source, e.g. model.material.enthalpy: 8.4e4; every key omitted
                                #   equals the truth's above (here all: the model is exact)
actuator:
  x_start: 0.2                  # m, scan start; the source starts here at rest, power off
  x_end: 1.2                    # m, scan end
  velocity_max: 0.2             # m/s, maximum speed along the path
  velocity_min: 0.0             # m/s, minimum speed along the path
  power_slew_max: 0.2           # [-], fraction of power_max the power may change per control step
  path:                         # raster path (README, "Panels"): passes along x between x_start
                                #   and x_end, alternating direction, joined by turns across
    first: 0.0                  # m, y of the first pass (with count)
    spacing: 0.0                # m, y distance from each pass to the next (with count)
    count: 0                    # passes from first at spacing; 0: the list y, or (both empty) one
                                #   pass along the panel's centre line y = width / 2
    y: []                       # m, y of each pass in order (instead of count)
    turn_speed: 0.1             # m/s, speed of the move across between passes
    turn_power: 0.0             # W, lamp power during a turn; a pass ends at its end once the
                                #   power is down to this
setpoint:
  cure: 0.6                     # [-], target cure conversion alpha, in [0, 0.99]
  margin: 0.0                   # m, the cure metrics are over the scanned area this far in from
                                #   its edges (x_start, x_end; a panel's first and last pass)
sensor:
  noise_std: 0.1                # K, IR camera noise std per cell and frame, in [0, 100]
estimator:
  type: perfect                 # perfect: the controller reads the plant truth; dekf: dual EKF
  dekf:                         # dual extended Kalman filter on the IR camera (docs/estimator.md)
    monomer_noise_std: 1.0e-4   # 1/sqrt(s), random-walk std of the normalised monomer M/M_init
    temperature_noise_std: 0.005 # K/sqrt(s), random-walk std of the temperature (model error)
    absorption_noise_std: 0.003 # 1/sqrt(s), random-walk std of eta while it is updated
    measurement_noise_std: 0.1  # K, camera noise std the filter assumes
    absorption_initial_std: 0.3 # [-], std of each cell's own part of the initial estimate eta = 1
    absorption_common_std: 0.0  # [-], std of the part all cells share (the panel's mean eta);
                                #   0: the cells' initial eta independent
    initial_temperature_spread: 0.02  # K, std of T(x, 0) about its mean over the first frame
    absorption_variation_weight: 50   # [-], lambda of the total-variation prior on ln(eta)
                                #   between neighbouring cells; 0: each cell on its own (off)
    freeze_irradiance: 1.0e-4   # [-], eta frozen below this fraction of the peak irradiance
    absorption_min: 0.05        # [-], lower bound of the eta estimate, in (0, 1]
    absorption_max: 5.0         # [-], upper bound of the eta estimate, >= 1
    thermal_gain_initial_std: 0.0 # [-], std of the prior on the thermal gain G = dH M_init / rho_c
                                #   relative to the model's, in [0, 1]; 0: G is the model's (known)
    conduction: true            # true: neighbours' estimated T enter as a known conduction input
    cell_size: 0.01             # m, the filter's cells: groups of round(cell_size / dx) >= 1 plant
                                #   cells, their pixels averaged; must divide target.cells
controller:
  type: open_loop               # open_loop: constant (or scheduled) velocity and power; mpc;
                                #   rule_based: coordinated rules on the estimate; oracle: the
                                #   schedule optimised on the truth before the run (docs/oracle.md)
  horizon:
    prediction: 8               # control steps, prediction horizon H_p
    control: 6                  # control steps, control horizon H_u (<= prediction)
  velocity: 0.2                 # m/s, open-loop scan velocity, in [velocity_min, velocity_max]
  power: 300.0                  # W, open-loop power, at most source.power_max
                                #   (velocity, power and schedule are checked for open_loop only)
  schedule:                     # open-loop schedule, piecewise linear in time; empty: constant
    t: []                       # s, schedule times, strictly increasing
    velocity: []                # m/s, velocity at each schedule time, within the actuator limits
    power: []                   # W, power at each schedule time, at most source.power_max
  mpc:                          # model predictive control (docs/mpc.md, sections 8-10)
    formulation: tracking       # tracking: reference from a whole-scan plan; paper: the paper's
                                #   constant set point with Q on the footprint (fails, see docs)
    half_width: 0.0             # m, triangle half width w; 0: area matched, pi * source.distance
    state_weight: 1.0           # [-], q on the predicted cure error, per cell and step
    under_cure_weight: 3.0      # [-], factor on q behind the source where under-cure is predicted
    power_increment_weight: 1.0e-3    # [-], r on (du_m / u_max)^2 (tracking: deviation from plan)
    position_increment_weight: 1.0e-1 # [-], r on (dx_a / (v_max dt_c))^2 (tracking: from plan)
    progress_reward: 1.0e-4     # [-], reward per v_max * dt_c of position at the end of H_u
    power_floor: 0.2            # [-], fraction of u_max: floor of the power linearisation point
    need_correction: 1.0        # [-], share of each cell's need missed by the plan asked at once
    plan:                       # whole-scan plan (tracking formulation), re-fitted every step
      node_spacing: 0.02        # m, length of the plan's constant-density segments
      smoothing: 1.0e-1         # [-], weight of the density's squared differences (relative)
    solver:                     # the QP: dense active set, NLopt SLSQP as its fallback
      max_iterations: 200       # cap on the iterations of either method
      tolerance: 1.0e-10        # relative step tolerance (xtol_rel)
  rule_based:                   # coordinated rules on the estimate (docs/rule-based.md)
    lookahead: 0.1              # m ahead of the source: the cells the pass must serve, in [0, 1]
    lookbehind: 0.05            # m behind it: the cells whose shortfall slows it, in [0, 1]
  oracle:                       # the whole schedule optimised on the truth (docs/oracle.md)
    node_spacing: 0.2           # s between the schedule's nodes (whole control steps, >= 1)
    time_weight: 2.0e-6         # per s of process time, against the mean squared cure deviation
    max_evaluations: 2000       # cap on SLSQP's cost evaluations of the final optimisation
    tolerance: 1.0e-8           # relative cost tolerance of SLSQP (ftol_rel)
    process_time: 0             # s; 0: searched (time_weight); > 0: fixed, in whole control
                                #   steps, within what the limits allow
output:
  path: ""                      # HDF5 output file; empty: results/<name>.h5
  level: full                   # full: every history; final: the last record of each (time, x)
                                # history over x, the per-step histories and the metrics;
                                # metrics: metrics, input and provenance only (README, "Output file")
  frames: float64               # element type of the stored camera frames: float64 or float32
  frame_interval: 1             # k: the (time, [y,] x) histories keep every k-th control step and
                                #   the last, on their own time axis /frame_time when k > 1

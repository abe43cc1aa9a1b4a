# What estimating the thermal gain G = dH M_init / rho_c costs and buys (docs/estimator.md,
# section 4.2), on scenario 1 (uniform absorption 1, set point 0.5): the estimator with G known
# (the model's), with G estimated, and with G and the panel's common absorption offset estimated,
# each with the model's enthalpy exact and 10 % off, over 12 camera-noise seeds.
#   build-tests/app/curesim sweep scenarios/sweeps/thermal-gain-uniform-low.yaml -j 2
# summary-stats.csv: cure_rms_deviation, cure_max_deviation and estimate_thermal_gain_error per
# point (mean, std, p5/p50/p95 over the seeds).
name: thermal-gain-uniform-low
scenario: ../uniform-low.yaml
cases:
  - {estimator.dekf.thermal_gain_initial_std: 0.0, estimator.dekf.absorption_common_std: 0.0}
  - {estimator.dekf.thermal_gain_initial_std: 0.1, estimator.dekf.absorption_common_std: 0.0}
  - {estimator.dekf.thermal_gain_initial_std: 0.1, estimator.dekf.absorption_common_std: 0.2}
grid:
  model.material.enthalpy: [8.0e4, 8.8e4, 7.2e4]
seeds: {first: 1, count: 12}

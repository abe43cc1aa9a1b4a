# What estimating the thermal gain G = dH M_init / rho_c costs and buys (docs/estimator.md,
# section 4.2), on scenario 3 (uneven absorption) and on panels of uniform absorption 0.7 and 1.3
# (a coating batch that absorbs less or more all over): the estimator with G known (the model's),
# with G estimated, and with G and the panel's common absorption offset estimated, each with the
# model's enthalpy exact and 10 % off, over 12 camera-noise seeds.
#   build-tests/app/curesim sweep scenarios/sweeps/thermal-gain-uneven.yaml -j 2
# summary-stats.csv: cure_rms_deviation, cure_max_deviation and estimate_thermal_gain_error per
# point (mean, std, p5/p50/p95 over the seeds).
name: thermal-gain-uneven
scenario: ../uneven.yaml
cases:
  - {estimator.dekf.thermal_gain_initial_std: 0.0, estimator.dekf.absorption_common_std: 0.0}
  - {estimator.dekf.thermal_gain_initial_std: 0.1, estimator.dekf.absorption_common_std: 0.0}
  - {estimator.dekf.thermal_gain_initial_std: 0.1, estimator.dekf.absorption_common_std: 0.2}
grid:
  target.absorption:
    - {x: [0.0, 0.33, 0.35, 0.55, 0.57, 0.78, 0.8, 1.0, 1.02, 1.4], eta: [1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0]}   # as shipped
    - 0.7
    - 1.3
  model.material.enthalpy: [8.0e4, 8.8e4, 7.2e4]
seeds: {first: 1, count: 12}

# Joint Monte Carlo over model error on scenarios/uniform-low.yaml: the plant's truth as shipped, all 11
# model parameters (what the DEKF and the MPC believe, README "Truth and model") drawn together,
# each uniform over the range of model-error-oat-uniform-low.yaml (truth -delta to +delta; uniform
# because delta is a tolerance band, not a measured spread), 500 samples by latin hypercube, with
# the thermal gain G = dH M_init / rho_c estimated online (estimator.dekf.thermal_gain_initial_std
# 0.1 with absorption_common_std 0.2; both 0, G known, by default). Camera noise: the scenario's
# seed. The three Monte Carlo files share the sample seed, so sample k is the same model error on
# each panel.
#   build/app/curesim sweep scenarios/sweeps/model-error-monte-carlo-uniform-low.yaml -j 2
# writes results/model-error-monte-carlo-uniform-low/run-0000.h5 ... run-0499.h5, summary.csv (one row
# per sample, its draws in the model.* columns) and summary-stats.csv (mean, std, p5, p50, p95 of
# every metric over the samples). docs/robustness.md (scripts/robustness-study.sh) reports them.
name: model-error-monte-carlo-uniform-low
scenario: ../uniform-low.yaml
set:
  estimator.dekf.thermal_gain_initial_std: 0.1       # G estimated ...
  estimator.dekf.absorption_common_std: 0.2          # ... with the panel's common absorption
sample:
  count: 500
  seed: 2027
  method: latin_hypercube
  draws:
    model.material.kp_over_sqrt_kt: {uniform: [0.1488, 0.2232]}     # truth 0.186, +-20 %
    model.material.quantum_yield: {uniform: [0.48, 0.72]}            # truth 0.6, +-20 %
    model.material.absorptivity: {uniform: [8.0, 12.0]}              # truth 10, +-20 %
    model.material.photoinitiator: {uniform: [68.0, 102.0]}          # truth 85, +-20 %
    model.material.enthalpy: {uniform: [72000, 88000]}               # truth 80000, +-10 %
    model.material.heat_capacity: {uniform: [5.364e7, 6.556e7]}      # truth 5.96e7, +-10 %
    model.material.monomer_initial: {uniform: [4500, 5500]}          # truth 5000, +-10 %
    model.material.heat_loss: {uniform: [280000, 520000]}            # truth 400000, +-30 %
    model.material.conductivity: {uniform: [400, 1200]}              # truth 800, +-50 %
    model.source.distance: {uniform: [0.045, 0.055]}                 # truth 0.05 m, +-5 mm
    model.material.ambient_temperature: {uniform: [295, 301]}        # truth 298 K, +-3 K

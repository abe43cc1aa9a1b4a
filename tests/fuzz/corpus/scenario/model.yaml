name: model-error
material: {enthalpy: 8.0e4, heat_loss: 4.0e5}
model:
  material: {enthalpy: 8.8e4, kp_over_sqrt_kt: 0.15, bleaching: false}
  source: {distance: 0.055}
estimator:
  type: dekf
  dekf: {thermal_gain_initial_std: 0.1, absorption_common_std: 0.2}

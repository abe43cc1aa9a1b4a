scenario: base.yaml
grid: {setpoint.cure: [0.4, 0.5]}
sample:
  count: 3
  seed: 7
  method: latin_hypercube
  draws:
    material.enthalpy: {normal: {mean: 8.0e4, std: 4.0e3}}
    source.distance: {uniform: [0.045, 0.055]}
    material.kp_over_sqrt_kt: {log_normal: {median: 0.186, sigma: 0.2}}

# Paper scenario 2: uniform absorption, cure set point 0.8. In the paper the power stays at its
# maximum almost all the way and the velocity is regulated below its maximum.
# For now the scan is open loop (the only controller implemented) with the perfect estimator.
name: uniform-high
seed: 1
time:
  t_end: 12            # s
setpoint:
  cure: 0.8
estimator:
  type: perfect
controller:
  type: open_loop
  velocity: 0.2        # m/s
  power: 300           # W
output:
  path: results/uniform-high.h5

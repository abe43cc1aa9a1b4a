# Paper scenario 1: uniform absorption, cure set point 0.5. In the paper the source dwells at the
# start, then runs at (or near) full speed while the power is regulated below its maximum.
# For now the scan is open loop (the only controller implemented) with the perfect estimator.
name: uniform-low
seed: 1
time:
  t_end: 12            # s
setpoint:
  cure: 0.5
estimator:
  type: perfect
controller:
  type: open_loop
  velocity: 0.2        # m/s
  power: 300           # W
output:
  path: results/uniform-low.h5

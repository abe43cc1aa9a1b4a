# Paper scenario 3: uneven absorption, cure set point 0.6. A low-absorption zone (eta 0.6 over
# 0.35-0.55 m) and a high-absorption zone (eta 1.4 over 0.8-1.0 m), 1.0 elsewhere; each zone keeps
# its value over the whole stated interval, with 0.02 m linear ramps just outside its edges.
# Model predictive control (docs/mpc.md) on the estimate of the dual EKF, which infers cure and
# the unknown absorption from the IR camera (docs/estimator.md).
name: uneven
seed: 1
time:
  t_end: 12            # s
target:
  absorption:
    x:   [0.0, 0.33, 0.35, 0.55, 0.57, 0.78, 0.8, 1.0, 1.02, 1.4]   # m
    eta: [1.0, 1.0,  0.6,  0.6,  1.0,  1.0,  1.4, 1.4, 1.0,  1.0]   # -
setpoint:
  cure: 0.6
estimator:
  type: dekf           # dual EKF on the IR camera frames (docs/estimator.md)
controller:
  type: mpc            # tracking formulation, defaults of configs/default.yaml
output:
  path: results/uneven.h5

# Paper scenario 1: uniform absorption, cure set point 0.5. In the paper the source dwells at the
# start, then runs at (or near) full speed while the power is regulated below its maximum.
# Model predictive control (docs/mpc.md) on the estimate of the dual EKF, which infers cure and
# absorption from the IR camera (docs/estimator.md). `--set estimator.type=perfect` gives the
# controller the plant truth; `--set controller.mpc.formulation=paper` runs the paper's literal
# formulation, which stalls at x_start.
name: uniform-low
seed: 1
time:
  t_end: 12            # s
setpoint:
  cure: 0.5
estimator:
  type: dekf           # dual EKF on the IR camera frames (docs/estimator.md)
controller:
  type: mpc            # tracking formulation, defaults of configs/default.yaml
output:
  path: results/uniform-low.h5

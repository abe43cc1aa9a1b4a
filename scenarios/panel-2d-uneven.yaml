# The panel of panel-2d.yaml with uneven absorption: a low-absorption patch (eta 0.6 over
# x 0.4-0.6 m, y 0.15-0.35 m) and a high-absorption one (eta 1.4 over x 0.8-1.0 m, y 0.25-0.45 m),
# 1.0 elsewhere, each keeping its value over its whole stated rectangle, with 0.02 m bilinear ramps
# just outside its edges; each patch lies across three passes (y = 0.18, 0.26 and 0.34 m; 0.26,
# 0.34 and 0.42 m).
# The DEKF and the MPC of panel-2d.yaml; the open-loop baseline (`--set controller.type=open_loop`)
# is the same scan as there, tuned for the nominal panel: what a line runs without feedback
# (docs/panels.md).
name: panel-2d-uneven
seed: 1
time:
  t_end: 60            # s
target:
  length: 1.4          # m
  cells: 140
  width: 0.6           # m
  cells_across: 60
  absorption:
    x: [0.0, 0.38, 0.4, 0.6, 0.62, 0.78, 0.8, 1.0, 1.02, 1.4]   # m
    y: [0.0, 0.13, 0.15, 0.23, 0.25, 0.35, 0.37, 0.45, 0.47, 0.6]   # m
    eta:                # one row over x per y above
      - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # y = 0
      - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # y = 0.13
      - [1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # y = 0.15
      - [1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # y = 0.23
      - [1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0]   # y = 0.25
      - [1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0]   # y = 0.35
      - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0]   # y = 0.37
      - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0]   # y = 0.45
      - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # y = 0.47
      - [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0]   # y = 0.6
actuator:
  path:
    first: 0.1         # m
    spacing: 0.08      # m
    count: 6
setpoint:
  cure: 0.6
  margin: 0.1          # m: the metrics are over the interior
estimator:
  type: dekf
controller:
  type: mpc
  mpc:
    plan:
      smoothing: 0.01  # the plan's fit on a panel (docs/panels.md)
  velocity: 0.2        # m/s, the open-loop baseline's scan
  power: 37.24         # W: tuned on the nominal panel (panel-2d.yaml)
output:
  path: results/panel-2d-uneven.h5
  level: final

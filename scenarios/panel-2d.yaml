# A panel, not a strip: 1.4 x 0.6 m at 1 cm cells (140 x 60), uniform absorption, cure set point
# 0.6, scanned on a raster of six passes along x (y = 0.1 ... 0.5 m, 0.08 m apart), the even ones
# forward and the odd ones back, joined by turns across with the lamp off (README, "Panels").
# The DEKF estimates the panel from the IR camera's 2-D frames and the MPC sets power and speed
# along the path, so that the interior (`setpoint.margin` 0.1 m in from the scan's ends and from
# the first and last pass: x 0.3-1.1 m, y 0.2-0.4 m) ends at the set point (docs/panels.md).
# The open-loop baseline is the scan below at full speed with the power tuned so that the
# interior's mean cure is the set point: `--set controller.type=open_loop`.
name: panel-2d
seed: 1
time:
  t_end: 60            # s; the raster takes 39-40 s (the open loop 35 s)
target:
  length: 1.4          # m
  cells: 140
  width: 0.6           # m
  cells_across: 60
  absorption: 1.0
actuator:
  path:
    first: 0.1         # m, y of the first pass
    spacing: 0.08      # m: 0.1 leaves a ripple across the passes (docs/panels.md section 5)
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
  power: 37.24         # W: interior mean cure 0.6000 on this panel (docs/panels.md)
output:
  path: results/panel-2d.h5
  level: final         # the final fields and the per-step histories (a full file: 113 MB)

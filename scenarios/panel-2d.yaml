# A panel, not a strip: 1.4 x 0.6 m at 1 cm cells (140 x 60), uniform absorption, cure set point
# 0.6, scanned on a raster of five passes along x (y = 0.1 ... 0.5 m, 0.1 m apart), the even ones
# forward and the odd ones back, joined by turns across with the lamp off (README, "Panels").
# The open-loop scan at full speed with the power tuned so that the interior (0.1 m in from the
# scan's ends and from the first and last pass: x 0.3-1.1 m, y 0.2-0.4 m) ends with a mean cure
# at the set point (docs/panels.md). The estimator and the controller that act on a panel's
# camera frames come later: a panel takes the open loop and the perfect estimator for now.
name: panel-2d
seed: 1
time:
  t_end: 40            # s; the raster takes 29.2 s
target:
  length: 1.4          # m
  cells: 140
  width: 0.6           # m
  cells_across: 60
  absorption: 1.0
actuator:
  path:
    first: 0.1         # m, y of the first pass
    spacing: 0.1       # m
    count: 5
setpoint:
  cure: 0.6
estimator:
  type: perfect
controller:
  type: open_loop
  velocity: 0.2        # m/s
  power: 56.44         # W: interior mean cure 0.6000 on this panel (docs/panels.md)
output:
  path: results/panel-2d.h5
  level: final         # the final fields and the per-step histories (a full file: 113 MB)

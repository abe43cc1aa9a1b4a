# Set point x velocity limit on the paper's scenario 1 (uniform absorption): 4 x 2 = 8 runs.
#   build/app/curesim sweep scenarios/sweeps/setpoint-velocity.yaml -j 2
# writes results/setpoint-velocity/run-0000.h5 ... run-0007.h5 and summary.csv. Run order: the
# grid keys in the order written, the last varying fastest (run-0001 is cure 0.4, velocity 0.2).
name: setpoint-velocity
scenario: ../uniform-low.yaml
grid:
  setpoint.cure: [0.4, 0.5, 0.6, 0.7]
  actuator.velocity_max: [0.15, 0.2]      # m/s

scenario: base.yaml
cases:
  - {controller.velocity: 0.15}
seeds: [1, 2]

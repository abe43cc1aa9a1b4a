scenario: base.yaml
set: {time.t_end: 2}
grid: {setpoint.cure: [0.4, 0.5]}
seeds: {first: 1, count: 2}

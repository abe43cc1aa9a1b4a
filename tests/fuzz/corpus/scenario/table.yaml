target:
  absorption: {x: [0.0, 0.5, 1.4], eta: [1.0, 0.6, 1.4]}
controller: {type: open_loop, velocity: 0.1}

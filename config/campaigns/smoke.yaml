# A small campaign for a first try and the test suite: two contenders, a 60 s heading step.
name: smoke
seed: 7
runs_per_cell: 3
scenarios: [paper-heading-step]
plants: [remus100]
contenders:
  discrete-mpc: {}
  classical: {controllers: {controller.kind: classical}}
perturbations:
  hydrodynamic_scale: {uniform: [0.9, 1.1]}
  net_buoyancy: {normal: [0.0, 2.0]}
  current.speed: {uniform: [0.0, 0.2]}
  current.direction: {uniform: [0.0, 6.283185307179586]}
  seed: {integers: [0, 1000000]}
  noise.angle_std: 0.001
  initial.heading: {uniform: [-0.1, 0.1]}

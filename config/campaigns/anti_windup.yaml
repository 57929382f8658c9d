# The 100 m depth step at 1.54 m/s (paper-depth, 300 s) side by side: the discrete MPC, the
# classical cascade with anti-windup, and the same cascade without it (its depth integrator
# winds up over the ~190 s pitch-limited dive: the vehicle never stops diving within the run).
#   auv_mpc_campaign config/campaigns/anti_windup.yaml --out runs/anti_windup/
name: anti-windup
seed: 100
runs_per_cell: 20
scenarios: [paper-depth]
plants: [remus100]
contenders:
  discrete-mpc: {}
  classical: {controllers: {controller.kind: classical}}
  classical-no-anti-windup:
    controllers: {controller.kind: classical}
    depth_controller: {classical.anti_windup: false}
perturbations:
  hydrodynamic_scale: {uniform: [0.9, 1.1]}
  net_buoyancy: {normal: [0.0, 2.0]}
  current.speed: {uniform: [0.0, 0.2]}
  current.direction: {uniform: [0.0, 6.283185307179586]}
  seed: {integers: [0, 1000000]}
  noise.position_std: 0.02
  noise.angle_std: 0.002

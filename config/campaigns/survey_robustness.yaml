# The headline comparison (docs/campaigns.md): the three contenders on the remus100 survey leg
# (dive to 30 m, 90 deg turn at 120 s, slow to 1 m/s at 180 s), 200 perturbed vehicles each.
# Every contender meets the same 200 vehicles (replicate r draws the same perturbations).
#   auv_mpc_campaign config/campaigns/survey_robustness.yaml --out runs/survey_robustness/
name: survey-robustness
description: discrete vs continuous Laguerre MPC vs classical PID on a perturbed REMUS 100
seed: 2026
runs_per_cell: 200
scenarios: [survey]
plants: [remus100]
contenders:
  discrete-mpc: {}                                          # config/auv_mpc.yaml as shipped
  continuous-mpc: {controllers: {mpc.form: continuous}}     # the paper's eq. (14)-(15)
  classical: {controllers: {controller.kind: classical}}    # PID cascade, core/classical.py
perturbations:
  hydrodynamic_scale: {uniform: [0.8, 1.2]}       # every hydrodynamic coefficient, +-20 %
  net_buoyancy: {normal: [0.0, 3.0]}              # N (Prestero's REMUS: +7 N)
  current.speed: {uniform: [0.0, 0.3]}            # m/s
  current.direction: {uniform: [0.0, 6.283185307179586]}  # rad, towards, from north
  seed: {integers: [0, 1000000]}                  # sensor-noise seed
  noise.position_std: 0.02                        # m (the estimators' measurement_std)
  noise.angle_std: 0.002                          # rad
  noise.linear_velocity_std: 0.01                 # m/s
  noise.angular_velocity_std: 0.002               # rad/s
  initial.depth: {uniform: [0.0, 2.0]}            # m
  initial.heading: {uniform: [-0.3, 0.3]}         # rad

# Closed-loop scenarios for the headless simulator (auv_mpc_sim --scenario NAME).
# The one source of scenario data; read by auv_mpc_ros.core.scenarios.
#
# Units: speed m/s (surge u), heading rad (compass, clockwise from north), depth m (positive
# down), time s.  Each scenario gives
#   duration   run length (s), one control instant every 0.2 s
#   initial    the vehicle's initial speed, heading and depth (every other state starts at 0)
#   setpoints  per axis, one of
#                100.0                               constant from t = 0
#                [[0.0, 1.54], [180.0, 1.0]]         steps: [time, value] pairs, each held
#                                                    until the next
#                {steps: ..., sine: {amplitude: 0.5, period: 20.0, start: 0.0}}
#                                                    steps plus A sin(2 pi (t - start) / period)
#                                                    for t >= start
#              an axis without a set point holds its initial value.
#   plants     per-plant overrides of duration, initial and setpoints (keys of setpoints and
#              initial are merged axis by axis).
#
# Why the remus100 variants differ:
# - A 100 m depth change at 1.54 m/s with |pitch| <= 20 deg takes >= 191 s (vehicle_facts.md).
#   That holds on the paper's linear model too (z' = w - 1.54 theta): with the depth controller's
#   pitch limit the paper's 0-40 s window would show the dive a fifth done, so paper-depth runs
#   300 s on both plants.  (Without the pitch limit the linear plant reaches 100 m faster only by
#   pitching beyond 57 deg, and diverges for looser limits.)
# - The nonlinear plant has no free surface (it can fly above down = 0) and a real REMUS 100 is
#   slightly positively buoyant (Prestero: +7 N, plant_simulator net_buoyancy): steering and
#   speed runs start and hold at 5 m depth instead of at the surface.
# - The paper's speed model starts from rest; on remus100 a start from rest leaves the fins
#   without authority (depth is lost while the vehicle gathers way), so paper-speed starts at the
#   trim speed 1.54 m/s and steps down to the paper's 1 m/s.
# - A sinusoid the linear plant (38 deg/s yaw rate at full rudder) tracks within a 20 s period is
#   beyond REMUS turning; remus100 gets a 40 s period.

paper-depth:
  figure: Fig. 2
  description: depth step 0 -> 100 m at 1.54 m/s (Table II)
  duration: 300.0
  initial: {speed: 1.54, heading: 0.0, depth: 0.0}
  setpoints:
    depth: 100.0

paper-heading-step:
  figure: Fig. 3
  description: heading step 0 -> 1 rad at 1.54 m/s (Table II)
  duration: 20.0
  initial: {speed: 1.54, heading: 0.0, depth: 0.0}
  setpoints:
    heading: 1.0
  plants:
    remus100:
      duration: 60.0
      initial: {depth: 5.0}

paper-heading-sine:
  figure: Fig. 4
  description: sinusoidal heading set point, 0.5 rad amplitude, at 1.54 m/s
  duration: 40.0
  initial: {speed: 1.54, heading: 0.0, depth: 0.0}
  setpoints:
    heading: {steps: 0.0, sine: {amplitude: 0.5, period: 20.0, start: 0.0}}
  plants:
    remus100:
      duration: 120.0
      initial: {depth: 5.0}
      setpoints:
        heading: {steps: 0.0, sine: {amplitude: 0.5, period: 40.0, start: 0.0}}

paper-speed:
  figure: Fig. 5
  description: surge speed step to 1 m/s (from rest on linear, from 1.54 m/s on remus100)
  duration: 20.0
  initial: {speed: 0.0, heading: 0.0, depth: 0.0}
  setpoints:
    speed: 1.0
  plants:
    remus100:
      duration: 60.0
      initial: {speed: 1.54, depth: 5.0}

survey:
  figure: ''
  description: survey leg - dive to 30 m, turn 90 deg at 120 s, slow to 1 m/s at 180 s
  duration: 300.0
  initial: {speed: 1.54, heading: 0.0, depth: 0.0}
  setpoints:
    depth: 30.0
    heading: [[0.0, 0.0], [120.0, 1.5707963267948966]]
    speed: [[0.0, 1.54], [180.0, 1.0]]

# auv_mpc_ros parameters: the one source of numbers for the ROS nodes, the headless
# simulator and the design report.  ROS 2 params-file format (ros2 run ... --ros-args
# --params-file config/auv_mpc.yaml).  SI units and radians; floats keep a decimal point.
# Sign conventions (marine, as in the paper): depth positive down, pitch positive nose-up,
# heading clockwise from north; a positive rudder yaws to port, a positive stern plane
# pitches the nose down.

# "/**/<node>" matches that node in any namespace (the nodes run in /auv by default);
# "/**", at the end, holds what every node shares.  rcl applies sections in file order, a
# later one winning, and `-p name:=value` joins "/**": keeping "/**" last lets `-p` win
# (docs/ros_interface.md, "Parameter precedence").

/**/plant_simulator:
  ros__parameters:
    lockstep_timeout: 10.0       # s of wall time the plant waits for the commands of an
                                 # instant before it advances with the held ones
    lockstep_axes: [speed, steering, depth]  # controllers the plant waits for
    lockstep_subscribers: 0      # odom readers to wait for before the first instant (the
                                 # launcher's --processes: its mission and the controllers),
                                 # then also a publisher on each lockstep axis's command
    plant: remus100              # linear (the paper's decoupled models) | remus100 (6-DOF)
    integration_step: 0.01       # s, fixed-step RK4 (remus100) / exact ZOH step (linear)
    publish_rate: 50.0           # Hz, odom in real-time mode
    seed: 0                      # sensor-noise generator seed
    initial:
      depth: 0.0                 # m
      heading: 0.0               # rad
      speed: 1.54                # m/s
    vehicle: remus100            # vehicle file (config/vehicles/<name>.yaml, or a path): mass,
                                 # hydrodynamics, propeller and the actuator limits and lags
                                 # (remus100: fins 13.6 deg, 0.1 s lag; thrust 0..11 N, 0.5 s)
    current:
      speed: 0.0                 # m/s, horizontal ocean current
      direction: 0.0             # rad, direction the current flows towards, clockwise from north
      vertical: 0.0              # m/s, positive down
    noise:
      position_std: 0.0          # m
      angle_std: 0.0             # rad
      linear_velocity_std: 0.0   # m/s
      angular_velocity_std: 0.0  # rad/s
    hydrodynamic_scale: 1.0      # multiplies every hydrodynamic coefficient (robustness studies)
    net_buoyancy: 0.0            # N added to the vehicle file's buoyancy (remus100: neutral,
                                 # 299 N); Prestero's REMUS is +7.0 N (306 N), which needs
                                 # about -8.7 deg of stern plane to fly level at 1.54 m/s
    command_stale_periods: 10.0  # control periods (plant time) without a finite command on an
                                 # actuator's topic, once it has had one, before the plant
                                 # applies the vehicle failsafe below (ERROR): a lost autopilot
    vehicle_failsafe:            # the vehicle's own abort, as REMUS does on a lost autopilot
      thrust: 0.0                # N, propeller stopped
      rudder: 0.0                # rad, centred
      stern_plane: -0.1          # rad, rise (nose up; a positively buoyant vehicle surfaces)

/**/speed_controller:
  ros__parameters:
    model:
      source: vehicle            # vehicle: the launcher and auv_mpc_sim set mass, damping, the
                                 # lag and the drag coefficient from the vehicle file |
                                 # identified: the values below as written (auv_mpc_identify)
      mass: 31.41                # kg, m - X_u' (REMUS 100)
      damping: 4.99              # kg/s, tangent of the quadratic drag at 1.54 m/s
      thrust_deduction: 0.1
      actuator_time_constant: 0.0  # s, thrust lag in the MPC model (0.0: none); the
                                 # launcher and auv_mpc_sim set mass, damping, the lag and the
                                 # drag coefficient from the vehicle file
      drag_coefficient: 0.0      # N/(m/s)^2, surge drag C u|u|: the damping is then its tangent
                                 # 2 C u at each schedule speed (0.0: model.damping throughout)
      schedule_speeds: [0.75, 1.0, 1.25, 1.54, 1.85, 2.2]  # m/s: designs by surge speed
                                 # (with a drag coefficient: the drag tangent 2 C u there)
    estimator:                   # steady-state Kalman filter of the measured state, with an
                                 # input-disturbance state (on: remus100; the linear plant
                                 # is flown without, as in the paper)
      enabled: true
      process_std: 0.003         # per state and sample, in the state's unit
      disturbance_std: 0.3       # N per sample: the thrust needed changes fast in a dive
      measurement_std:           # sensor noise of each model state
        u: 0.01                    # m/s
        thrust: 0.05               # N (propeller thrust feedback, with the thrust lag model)
      current_std: 0.003         # m/s per sample: random walk of the horizontal current the
                                 # current observer (core/current.py) estimates, so that the
                                 # speed set point is the speed through the water; 0.0: over
                                 # ground
    controller:
      kind: mpc                  # mpc (the Laguerre MPC) | classical (PID autopilot below)
    mpc:
      form: discrete             # discrete (Laguerre DMPC) | continuous (the paper's
                                 # eq. 14-15 flown at control_period, continuous.* below)
      laguerre_pole: 0.5         # discrete Laguerre pole a, 0 <= a < 1
      laguerre_terms: 5          # N (Table II control horizon)
      prediction_horizon: 50     # Np (Table II)
      output_weight: 1.0         # Q = w C^T C on the augmented state
      input_rate_weight: 0.01    # R_L on the Laguerre coefficients (sum of Delta u^2)
      error_max: 0.1             # m/s: set-point governor, the speed error the MPC acts on
                                 # (0.0: none; the linear plant is flown without)
                                 # (a speed step is flown as a ramp: the thrust does not
                                 # hit 0 N, where a shaft-speed lag recovers slowly)
    continuous:
      laguerre_pole: 1.0         # 1/s, continuous Laguerre pole p (design report)
      prediction_time: 10.0      # s, Tp (= 50 x 0.2 s)
      input_constraint_samples: 5  # mpc.form continuous: input/rate limits on the first
                                 # 5 samples of the plan (state limits: all of Tp)
    classical:                   # controller.kind classical (core/classical.py): speed PI
      bandwidth: 0.5             # rad/s, closed-loop natural frequency (pole placement)
      damping: 1.0
      anti_windup: true          # conditional integration at the thrust limits
    limits:
      follow_vehicle: true       # auv_mpc_sim / the launcher set input_min/max to the vehicle's
                                 # actuator limits; false: the values below
      input_min: 0.0             # N
      input_max: 11.0            # N
      input_rate_max: 2.0        # N per control period
    failsafe:
      command: 0.0               # N, thrust while the state is stale (propeller stopped)
      hold_periods: 3.0          # control periods without a valid state before the node holds
                                 # its last command (WARN): a scheduling stall
      stale_periods: 10.0        # ... and before the failsafe (ERROR): a dead plant, 2 s
      setpoint_wait: 2.0         # s (steady clock) with a state, no set point and no publisher
                                 # on the set-point topic before the node holds the current
                                 # output as its set point (WARN)
    setpoint:
      min: 0.0                   # m/s
      max: 2.5                   # m/s

/**/steering_controller:
  ros__parameters:
    model:
      source: remus100           # paper (eq. 6 matrices, for the linear plant) | remus100
                                 # (its linearisation at 1.54 m/s, for the remus100 plant) |
                                 # identified (identified_file, written by auv_mpc_identify)
      vehicle: remus100          # vehicle file linearised for the remus100 model (the launcher
                                 # and auv_mpc_sim set plant_simulator.vehicle)
      actuator_time_constant: 0.1  # s, rudder servo lag in the MPC model (0.0: none)
      schedule_speeds: [0.75, 1.0, 1.25, 1.54, 1.85, 2.2]  # m/s: remus100 designs by surge speed
      identified_file: ''        # identified_models.yaml of auv_mpc_identify, for source identified
    estimator:                   # steady-state Kalman filter of the measured state, with an
                                 # input-disturbance state (on: remus100; the linear plant
                                 # is flown without, as in the paper)
      enabled: true
      process_std: 0.001         # per state and sample, in the state's unit
      disturbance_std: 0.01      # input unit per sample (random-walk input disturbance)
      measurement_std:           # sensor noise of each model state
        v: 0.01                    # m/s
        r: 0.002                   # rad/s
        psi: 0.002                 # rad
        rudder: 0.001              # rad (fin position feedback)
      current_std: 0.003         # m/s per sample: random walk of the current the velocity
                                 # sensors see (over ground) on top of the water-relative
                                 # velocity of the model; 0.0 = no current state
    controller:
      kind: mpc                  # mpc (the Laguerre MPC) | classical (PID autopilot below)
    mpc:
      form: discrete             # discrete (Laguerre DMPC) | continuous (the paper's
                                 # eq. 14-15 flown at control_period, continuous.* below)
      laguerre_pole: 0.5
      laguerre_terms: 5
      prediction_horizon: 50
      output_weight: 1.0
      input_rate_weight: 1.0
      error_max: 0.4             # rad (23 deg): set-point governor, the heading error the MPC
                                 # acts on (a 90 deg turn is flown with the set point 23 deg
                                 # ahead instead of a bang-bang rudder)
      increment_weight:          # ride quality, relative to 1 rad^2 of heading error
        psi: 41.0                  # (r Ts)^2: yaw rate (no turn overshoot: 41 holds every
                                   # variant's 1 rad and 90 deg turns within 1.6 deg, 30 let
                                   # scale 0.8 overshoot 2.05 deg)
      hold:                      # the heading-hold design, as depth's
        input_rate_weight: 1000.0  # R_L while holding (0.0: one design throughout)
        band: 0.02                 # rad (1.1 deg)
        command_time_constant: 0.3  # s: holding within the band, the MPC drives a command
                                 # filter with this lag, modelled as its actuator (0.0:
                                 # none).  With R_L, chosen for the loop's damping on the
                                 # scale 0.8 and 1.2 vehicles (core/loop_analysis.py; 1.0 s
                                 # and R_L 100 ran off under noise at scale 0.86, unstable
                                 # at 0.8 and 2.2 m/s; see docs/control.md)
    continuous:
      laguerre_pole: 1.0
      prediction_time: 10.0
      input_constraint_samples: 5
    classical:                   # controller.kind classical: heading PID on the Nomoto model
      bandwidth: 0.5             # rad/s, closed-loop natural frequency (pole placement)
      damping: 1.0
      integral_ratio: 0.1        # K_i = 0.1 w K_p (the w/10 rule)
      anti_windup: true          # conditional integration at the rudder limits
      reference_bandwidth: 0.4   # rad/s, second-order heading reference model
      turn_rate_max: 0.2         # rad/s, reference turn-rate limit
    limits:
      follow_vehicle: true       # auv_mpc_sim / the launcher set input_min/max to the vehicle's
                                 # actuator limits; false: the values below
      input_min: -0.237          # rad
      input_max: 0.237           # rad
      input_rate_max: 0.1        # rad per control period
    failsafe:
      command: 0.0               # rad, rudder while the state is stale (centred)
      hold_periods: 3.0          # control periods without a valid state before the node holds
                                 # its last command (WARN): a scheduling stall
      stale_periods: 10.0        # ... and before the failsafe (ERROR): a dead plant, 2 s
      setpoint_wait: 2.0         # s (steady clock) with a state, no set point and no publisher
                                 # on the set-point topic before the node holds the current
                                 # output as its set point (WARN)

/**/depth_controller:
  ros__parameters:
    model:
      source: remus100           # paper (eq. 8 matrices) | remus100, as for steering
      vehicle: remus100          # vehicle file linearised for the remus100 model, as steering
      actuator_time_constant: 0.1  # s, stern-plane servo lag in the MPC model (0.0: none)
      schedule_speeds: [0.75, 1.0, 1.25, 1.54, 1.85, 2.2]  # m/s: remus100 designs by surge speed
      identified_file: ''        # identified_models.yaml of auv_mpc_identify, for source identified
    estimator:                   # steady-state Kalman filter of the measured state, with an
                                 # input-disturbance state (on: remus100; the linear plant
                                 # is flown without, as in the paper)
      enabled: true
      process_std: 0.0005        # per state and sample, in the state's unit (lower than
                                 # steering: the pitch-rate cost's gains see sensor noise)
      disturbance_std: 0.01      # input unit per sample (random-walk input disturbance)
      measurement_std:           # sensor noise of each model state
        w: 0.01                    # m/s
        q: 0.002                   # rad/s
        z: 0.02                    # m (pressure sensor)
        theta: 0.002               # rad
        stern_plane: 0.001         # rad (fin position feedback)
      current_std: 0.003         # m/s per sample: random walk of the current the velocity
                                 # sensors see (over ground) on top of the water-relative
                                 # velocity of the model; 0.0 = no current state
    controller:
      kind: mpc                  # mpc (the Laguerre MPC) | classical (PID autopilot below)
    mpc:
      form: discrete             # discrete (Laguerre DMPC) | continuous (the paper's
                                 # eq. 14-15 flown at control_period, continuous.* below)
      laguerre_pole: 0.5
      laguerre_terms: 5
      prediction_horizon: 50
      output_weight: 1.0
      input_rate_weight: 20.0    # heavier than steering: damps the post-dive pitch ringing
                                 # on remus100 (fin lag, nonlinear lift), same settling
      error_max: 4.0             # m: set-point governor, the depth error the MPC acts on
                                 # (a 100 m step is flown with the set point 4 m ahead:
                                 # enough to hold the pitch limit, not a minimum-time QP)
      increment_weight:          # ride quality, on squared increments per sample relative
                                 # to 1 m^2 of depth error (see docs/control.md)
        theta: 30000.0             # (q Ts)^2: pitch rate
        q: 30000.0                 # (Delta q)^2: pitch acceleration
      hold:                      # the depth-hold design (see docs/control.md): flown once the
                                 # depth error is within band (out beyond twice the band)
        input_rate_weight: 20000.0  # R_L while holding: sensor noise moves the stern plane
                                 # less (0.0: one design throughout); 5e4 halves the
                                 # reversals but lets the depth wander 0.1 m rms
        band: 0.2                  # m
        command_time_constant: 0.0  # s, as steering's: none (1.0 halves the stern plane's
                                 # reversals under noise but adds 1-5 noise-free ones)
    continuous:
      laguerre_pole: 1.0
      prediction_time: 10.0
      input_constraint_samples: 5
    classical:                   # controller.kind classical: depth PI -> pitch PID cascade
      bandwidth: 1.2             # rad/s, pitch loop (must exceed the 0.84 rad/s restoring
                                 # frequency of remus100's pitch)
      damping: 1.0
      integral_ratio: 0.1        # K_i = 0.1 w K_p in both loops
      anti_windup: true          # false: the depth integrator winds up in a long dive
      outer_ratio: 0.2           # depth-loop bandwidth = 0.2 x the pitch loop's
    limits:
      follow_vehicle: true       # auv_mpc_sim / the launcher set input_min/max to the vehicle's
                                 # actuator limits; false: the values below
      input_min: -0.237          # rad
      input_max: 0.237           # rad
      input_rate_max: 0.1        # rad per control period
      pitch_max: 0.349           # rad (20 deg), enforced over the prediction horizon
      attitude_first_sample: 2   # first prediction sample of the pitch limit (sample 1 is
                                 # fixed by the present pitch rate: no fin can change it)
      depth_min: 0.0             # m, the surface
      depth_min_penalty: 10000.0 # slack weight: lets the ~1 cm inverse response of a dive
                                 # from the surface (RHP zero at +3.42) violate depth_min
    failsafe:
      command: -0.1              # rad, stern plane in the failsafe: negative = rise (nose up,
                                 # -5.7 deg), so a positively buoyant vehicle surfaces
      hold_periods: 3.0          # control periods without a valid state before the node holds
                                 # its last command (WARN): a scheduling stall
      stale_periods: 10.0        # ... and before the failsafe (ERROR): a dead plant, 2 s
      setpoint_wait: 2.0         # s (steady clock) with a state, no set point and no publisher
                                 # on the set-point topic before the node holds the current
                                 # output as its set point (WARN)
    envelope:
      abort_pitch: 0.5236        # rad (30 deg): |pitch| above it puts the depth axis in failsafe
      depth_margin: 5.0          # m below setpoint.max (the rating) that also aborts
      pitch_hysteresis: 0.0873   # rad (5 deg): back to control below abort_pitch - this
      depth_hysteresis: 2.0      # m: back to control above setpoint.max + depth_margin - this
    setpoint:
      min: 0.0                   # m
      max: 100.0                 # m, REMUS 100 depth rating

/**/guidance:
  ros__parameters:
    law: alos                    # alos: adaptive LOS (Fossen 2023), removes the cross-track
                                 # offset of a current | los: plain LOS, for comparison
    lookahead: 10.0              # m, LOS lookahead distance Delta
    adaptation_gain: 0.008       # rad/(m s), ALOS crab-angle adaptation gain gamma
    switch_distance: 10.0        # m: next leg when the along-track distance left is below this
    dive_angle: 0.2              # rad (11.5 deg), steepest depth ramp along a leg; below the
                                 # depth controller's limits.pitch_max
    max_crab: 0.6                # rad, bound of the crab-angle estimate
    capture_distance: 2.0        # m: the crab adapts on a leg once the cross-track error is
                                 # within this (no wind-up in the turn onto the leg)
    path_speed: 1.54             # m/s, speed of the legs of a mission/path message
    mission_file: ''             # mission file flown from the start ('' = wait for mission/path)
    cross_track_warn: 5.0        # m, /diagnostics WARN above this cross-track error

/**:
  ros__parameters:
    control_period: 0.2          # s, MPC sample time Ts (Table II) and lockstep period
    lockstep: false              # true: deterministic sim-time lockstep (the launcher's
                                 # default); false: real time, controllers on 5 Hz timers
    diagnostics_period: 1.0      # s of wall time between two /diagnostics statuses of a node
                                 # (a controller reports a change of level at once)
    plausibility:                # the states a REMUS 100 can report (core/state_integrity.py);
                                 # a controller rejects a finite state outside them like a NaN
                                 # one (docs/failure_modes.md); the plant does not use them
      position_max: 1000000.0    # m, |north| and |east| from the origin
      depth_min: -5.0            # m: 5 m above the surface (a wave crest, a noisy sensor)
      depth_max: 300.0           # m, 3x the 100 m rating (the envelope failsafe acts at 105 m)
      speed_max: 5.0             # m/s, |u|: 2x the 2.5 m/s the 11 N propeller gives
      cross_speed_max: 3.0       # m/s, |v| and |w|
      rate_max: 3.0              # rad/s, |p|, |q| and |r| (the agile linear model: 0.7 rad/s)
      fin_max: 0.35              # rad, |rudder| and |stern_plane| positions: 20 deg, above the
                                 # 13.6 deg (0.237 rad) fin stops
      thrust_min: -5.0           # N (the propeller gives [0, 11] N)
      thrust_max: 20.0           # N
    state_integrity:             # how controllers judge the stamps of odom and actuators
      future_tolerance: 0.2      # s a stamp may lead the controller's clock (real or sim time;
                                 # not checked in lockstep, where stamps are sim time)
      restart_jump: 1.0          # s: a backward stamp jump at least this large may be a
                                 # restarted plant (smaller ones are late or duplicate copies)
      restart_messages: 3        # consecutive states on the earlier timeline, none from the old
                                 # one in between, that confirm the restart ...
      restart_persistence: 0.5   # s (steady clock) ... over at least this long: a burst of late
                                 # copies is no restart (a lockstep plant repeats its instant
                                 # every 0.02 s while it waits)
      reset_interval: 5.0        # s (steady clock) between two controller resets at most

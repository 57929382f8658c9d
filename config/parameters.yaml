# What each parameter of the nodes means: type, accepted range, whether a change needs a
# restart (read_only) and a description with its unit, as `ros2 param describe` shows them.
# The values live in auv_mpc.yaml only; this file holds no defaults.  Read by
# auv_mpc_ros/nodes/param_schema.py; test_node_params.py checks that the two files and the
# parameters the nodes declare agree.
#
# Sections, and the nodes they describe:
#   shared               every node (the /** block of auv_mpc.yaml)
#   plant_simulator      the plant
#   controller           every <axis>_controller
#   controller_optional  every <axis>_controller; a params file may leave them out
#   controller_families  every <axis>_controller: each name that starts with the key
#   fin_controller       steering_controller and depth_controller
#   <axis>_controller    that controller
#   guidance             the guidance node
# Ranges: [low, high], inclusive; a node narrows the actuator and set-point ones to the
# vehicle of plant_simulator.vehicle.  Angles in rad (6.283185307179586 = 2 pi).
shared:
  diagnostics_period: {type: float, range: [0.01, 3600.0], read_only: true, description: wall time
      between two /diagnostics statuses (s); a controller reports a change of level at once}
  plausibility.position_max: {type: float, range: [1.0, 1000000000.0], description: 'largest plausible
      |north|, |east| (m)'}
  plausibility.depth_min: {type: float, range: [-1000.0, 0.0], description: 'shallowest plausible
      depth (m, negative: above the surface)'}
  plausibility.depth_max: {type: float, range: [1.0, 100000.0], description: deepest plausible depth
      (m)}
  plausibility.speed_max: {type: float, range: [0.1, 100.0], description: largest plausible |u| (m/s)}
  plausibility.cross_speed_max: {type: float, range: [0.1, 100.0], description: 'largest plausible
      |v|, |w| (m/s)'}
  plausibility.rate_max: {type: float, range: [0.1, 100.0], description: 'largest plausible |p|, |q|,
      |r| (rad/s)'}
  plausibility.fin_max: {type: float, range: [0.01, 3.141592653589793], description: largest plausible
      fin position (rad)}
  plausibility.thrust_min: {type: float, range: [-10000.0, 0.0], description: lowest plausible thrust
      (N)}
  plausibility.thrust_max: {type: float, range: [0.01, 10000.0], description: highest plausible thrust
      (N)}
  state_integrity.future_tolerance: {type: float, range: [0.0, 3600.0], description: seconds a state
      stamp may lead the controller's clock}
  state_integrity.restart_jump: {type: float, range: [0.0, 1000000.0], description: smallest backward
      stamp jump that may be a restarted plant (s)}
  state_integrity.restart_messages: {type: int, range: [1, 1000], description: consecutive states
      on the earlier timeline that confirm a restart}
  state_integrity.restart_persistence: {type: float, range: [0.0, 3600.0], description: least steady
      time the earlier timeline lasts to confirm a restart (s)}
  state_integrity.reset_interval: {type: float, range: [0.0, 3600.0], description: least steady time
      between two controller resets (s)}
plant_simulator:
  plant: {type: str, read_only: true, description: 'plant model: linear (the paper decoupled models)
      or remus100 (6-DOF)'}
  integration_step: {type: float, range: [0.0001, 0.2], read_only: true, description: fixed integration
      step (s)}
  publish_rate: {type: float, range: [0.1, 1000.0], read_only: true, description: odometry rate in
      real-time mode (Hz)}
  seed: {type: int, range: [0, 2147483647], read_only: true, description: sensor-noise generator seed}
  initial.depth: {type: float, range: [0.0, 1000.0], read_only: true, description: 'initial depth
      (m, positive down)'}
  initial.heading: {type: float, range: [-6.283185307179586, 6.283185307179586], read_only: true,
    description: 'initial compass heading (rad, clockwise from north)'}
  initial.speed: {type: float, range: [0.0, 5.0], read_only: true, description: initial surge speed
      (m/s)}
  vehicle: {type: str, read_only: true, description: 'vehicle file: a path or the name of a shipped
      one (remus100, remus100-nomunk); its 6-DOF parameters and actuator limits'}
  current.speed: {type: float, range: [0.0, 5.0], read_only: true, description: horizontal ocean current
      (m/s)}
  current.direction: {type: float, range: [-6.283185307179586, 6.283185307179586], read_only: true,
    description: 'direction the current flows towards (rad, clockwise from north)'}
  current.vertical: {type: float, range: [-5.0, 5.0], read_only: true, description: 'vertical current
      (m/s, positive down)'}
  noise.position_std: {type: float, range: [0.0, 100.0], read_only: true, description: position noise
      std (m)}
  noise.angle_std: {type: float, range: [0.0, 1.0], read_only: true, description: Euler angle noise
      std (rad)}
  noise.linear_velocity_std: {type: float, range: [0.0, 10.0], read_only: true, description: body
      velocity noise std (m/s)}
  noise.angular_velocity_std: {type: float, range: [0.0, 10.0], read_only: true, description: body
      rate noise std (rad/s)}
  hydrodynamic_scale: {type: float, range: [0.1, 10.0], read_only: true, description: factor on every
      hydrodynamic coefficient}
  net_buoyancy: {type: float, range: [-100.0, 100.0], read_only: true, description: buoyancy minus
      weight of remus100 (N); 0 = neutral trim}
  lockstep: {type: bool, read_only: true, description: 'sim-time lockstep: step on each control instant
      published by the plant (controllers step on odometry arrival instead of their timer); the plant
      publishes /clock'}
  control_period: {type: float, range: [0.01, 10.0], read_only: true, description: 'lockstep: simulated
      time between control instants (s); must equal the controllers'' control_period'}
  lockstep_timeout: {type: float, range: [0.01, 3600.0], read_only: true, description: 'lockstep:
      wall time to wait for the commands of an instant before advancing without them (s)'}
  lockstep_subscribers: {type: int, range: [0, 1000], read_only: true, description: 'lockstep: odom
      subscriptions to wait for before the first instant (any: also a publisher on each lockstep axis''s
      command topic)'}
  lockstep_axes: {type: list, read_only: true, description: 'lockstep: axes whose command the plant
      waits for at each instant (speed, steering, depth)'}
  command_stale_periods: {type: float, range: [1.0, 1000000.0], description: control periods without
      a command on an actuator before the vehicle failsafe}
  vehicle_failsafe.thrust: {type: float, range: [-100.0, 100.0], description: thrust of the vehicle
      failsafe (N)}
  vehicle_failsafe.rudder: {type: float, range: [-1.0, 1.0], description: rudder of the vehicle failsafe
      (rad)}
  vehicle_failsafe.stern_plane: {type: float, range: [-1.0, 1.0], description: stern plane of the
      vehicle failsafe (rad; negative = rise)}
controller:
  control_period: {type: float, range: [0.01, 10.0], read_only: true, description: MPC sample time
      Ts and timer period (s)}
  model.actuator_time_constant: {type: float, range: [0.0, 10.0], read_only: true, description: actuator
      lag in the MPC model (s); 0 = none}
  mpc.laguerre_pole: {type: float, range: [0.0, 0.99], read_only: true, description: 'discrete Laguerre
      pole a, 0 <= a < 1'}
  mpc.laguerre_terms: {type: int, range: [1, 50], read_only: true, description: number N of Laguerre
      terms}
  mpc.prediction_horizon: {type: int, range: [1, 1000], read_only: true, description: prediction horizon
      Np (samples)}
  mpc.output_weight: {type: float, range: [1.0e-09, 1000000000.0], description: weight Q on the tracking
      error}
  mpc.input_rate_weight: {type: float, range: [1.0e-09, 1000000000.0], description: weight R_L on
      the input moves}
  continuous.laguerre_pole: {type: float, range: [0.001, 100.0], read_only: true, description: 'continuous
      Laguerre pole p (1/s), design report'}
  continuous.prediction_time: {type: float, range: [0.1, 1000.0], read_only: true, description: 'continuous
      prediction time Tp (s), design report'}
  lockstep: {type: bool, read_only: true, description: 'sim-time lockstep: step on each control instant
      published by the plant (controllers step on odometry arrival instead of their timer)'}
  failsafe.stale_periods: {type: float, range: [1.0, 1000.0], description: control periods without
      a valid state before the failsafe command}
  failsafe.hold_periods: {type: float, range: [1.0, 1000.0], description: control periods without
      a valid state before the last command is held}
  failsafe.setpoint_wait: {type: float, range: [0.0, 3600.0], description: steady seconds with a state
      but no set point nor set-point publisher before the current output is held}
  limits.follow_vehicle: {type: bool, read_only: true, description: limits.input_min/max are the vehicle's
      actuator limits (plant_simulator.vehicle) when the launcher or auv_mpc_sim matches the controllers
      to the plant}
controller_optional:
  estimator.enabled: {type: bool, read_only: true, description: 'steady-state Kalman filter of the
      measured state, with an input-disturbance state'}
  estimator.process_std: {type: float, range: [0.0, 1000.0], read_only: true, description: estimator
      process noise std per state and sample (the state's unit)}
  estimator.disturbance_std: {type: float, range: [0.0, 1000.0], read_only: true, description: estimator
      input-disturbance std per sample (input unit)}
  estimator.current_std: {type: float, range: [0.0, 10.0], read_only: true, description: estimator
      current-state std per sample (m/s); 0 = no current state}
  limits.attitude_first_sample: {type: int, range: [1, 1000], read_only: true, description: 'depth:
      first prediction sample of the pitch limit'}
  mpc.error_max: {type: float, range: [0.0, 1000000000.0], read_only: true, description: 'set-point
      governor: largest output error the MPC acts on (0 = none)'}
  mpc.hold.input_rate_weight: {type: float, range: [0.0, 1000000000000.0], read_only: true,
    description: 'hold design: input-rate weight R_L flown once the output holds its set point
      (0 = one design)'}
  mpc.hold.band: {type: float, range: [0.0, 1000000000.0], read_only: true, description: 'hold design:
      output error band of the hold (output unit)'}
  mpc.hold.command_time_constant: {type: float, range: [0.0, 1000.0], read_only: true,
    description: 'hold design: time constant of the modelled command filter within the band (s;
      0 = none)'}
  model.drag_coefficient: {type: float, range: [0.0, 10000.0], read_only: true, description: 'speed:
      quadratic surge drag C (N/(m/s)^2); the model damping is then 2 C u at each scheduled speed'}
  model.vehicle: {type: str, read_only: true, description: vehicle file whose linearisation is the
      remus100 model (set by the launcher from plant_simulator.vehicle)}
  continuous.input_constraint_samples: {type: int, range: [1, 1000], read_only: true, description: 'continuous
      MPC: samples of the plan with input and rate limits'}
  controller.kind: {type: str, read_only: true, description: 'control law: mpc (Laguerre MPC) or classical
      (PID autopilot, classical.*)'}
  mpc.form: {type: str, read_only: true, description: 'MPC form: discrete (Laguerre DMPC) or continuous
      (eq. 14-15 of the paper flown at control_period, continuous.*)'}
  classical.bandwidth: {type: float, range: [0.001, 100.0], read_only: true, description: 'classical:
      closed-loop natural frequency of the (inner) loop (rad/s)'}
  classical.damping: {type: float, range: [0.001, 10.0], read_only: true, description: 'classical:
      closed-loop damping ratio'}
  classical.integral_ratio: {type: float, range: [0.0, 10.0], read_only: true, description: 'classical:
      K_i = ratio x bandwidth x K_p'}
  classical.anti_windup: {type: bool, read_only: true, description: 'classical: conditional integration
      at the limits'}
  classical.outer_ratio: {type: float, range: [0.001, 1.0], read_only: true, description: 'classical
      depth: depth-loop over pitch-loop bandwidth'}
  classical.reference_bandwidth: {type: float, range: [0.001, 100.0], read_only: true, description: 'classical
      heading: reference-model natural frequency (rad/s)'}
  classical.turn_rate_max: {type: float, range: [0.001, 10.0], read_only: true, description: 'classical
      heading: reference turn-rate limit (rad/s)'}
controller_families:
  estimator.measurement_std.: {type: float, range: [0.0, 1000.0], read_only: true, description: 'estimator:
      sensor noise std of this model state (the state''s unit)'}
  mpc.increment_weight.: {type: float, range: [0.0, 1000000000000.0], read_only: true, description: weight
      on the squared per-sample increment of this model state (ride quality)}
speed_controller:
  model.source: {type: str, read_only: true, description: 'speed model: vehicle (mass, drag and lag
      set from the vehicle file by the launcher and auv_mpc_sim) or identified (the model.* values
      as given, e.g. by auv_mpc_identify)'}
  model.mass: {type: float, range: [0.1, 10000.0], read_only: true, description: surge mass m - X_u'
      (kg)}
  model.damping: {type: float, range: [0.0, 10000.0], read_only: true, description: linear surge damping
      R (kg/s)}
  model.thrust_deduction: {type: float, range: [0.0, 0.99], read_only: true, description: thrust deduction
      t_p}
  model.schedule_speeds: {type: list, read_only: true, description: surge speeds (m/s) of the speed
      designs (used with model.drag_coefficient)}
  limits.input_min: {type: float, range: [-100.0, 100.0], description: lowest thrust command (N)}
  limits.input_max: {type: float, range: [-100.0, 100.0], description: highest thrust command (N)}
  limits.input_rate_max: {type: float, range: [1.0e-06, 100.0], description: largest thrust change
      per period (N)}
  failsafe.command: {type: float, range: [-100.0, 100.0], description: thrust while the state is stale
      (N)}
  setpoint.min: {type: float, range: [0.0, 5.0], description: lowest accepted speed set point (m/s)}
  setpoint.max: {type: float, range: [0.0, 5.0], description: highest accepted speed set point (m/s)}
fin_controller:
  limits.input_min: {type: float, range: [-1.0, 1.0], description: lowest fin command (rad)}
  limits.input_max: {type: float, range: [-1.0, 1.0], description: highest fin command (rad)}
  limits.input_rate_max: {type: float, range: [1.0e-06, 1.0], description: largest fin change per
      period (rad)}
steering_controller:
  model.source: {type: str, read_only: true, description: 'MPC model: paper (the printed matrices),
      remus100 (its linearisation) or identified (model.identified_file)'}
  model.identified_file: {type: str, read_only: true, description: identified_models.yaml of auv_mpc_identify
      (model.source identified)}
  model.schedule_speeds: {type: list, read_only: true, description: surge speeds (m/s) of the remus100
      designs the controller switches between (nearest to u)}
  failsafe.command: {type: float, range: [-1.0, 1.0], description: rudder while the state is stale
      (rad)}
depth_controller:
  model.source: {type: str, read_only: true, description: 'MPC model: paper (the printed matrices),
      remus100 (its linearisation) or identified (model.identified_file)'}
  model.identified_file: {type: str, read_only: true, description: identified_models.yaml of auv_mpc_identify
      (model.source identified)}
  model.schedule_speeds: {type: list, read_only: true, description: surge speeds (m/s) of the remus100
      designs the controller switches between (nearest to u)}
  limits.pitch_max: {type: float, range: [0.01, 1.5], description: pitch limit over the horizon (rad)}
  limits.depth_min: {type: float, range: [0.0, 1000.0], description: shallowest depth over the horizon
      (m)}
  limits.depth_min_penalty: {type: float, range: [1.0e-06, 1000000000000.0], description: slack weight
      of the depth_min limit}
  setpoint.min: {type: float, range: [0.0, 1000.0], description: shallowest accepted depth set point
      (m)}
  setpoint.max: {type: float, range: [0.0, 1000.0], description: deepest accepted depth set point
      (m)}
  failsafe.command: {type: float, range: [-1.0, 1.0], description: stern plane while the state is
      stale or the vehicle is outside its envelope (rad; negative = rise)}
  envelope.abort_pitch: {type: float, range: [0.01, 1.5], description: '|pitch| that puts the depth
      axis in failsafe (rad)'}
  envelope.depth_margin: {type: float, range: [0.0, 1000.0], description: depth below setpoint.max
      that puts the depth axis in failsafe (m)}
  envelope.pitch_hysteresis: {type: float, range: [0.0, 1.5], description: control resumes below abort_pitch
      minus this (rad)}
  envelope.depth_hysteresis: {type: float, range: [0.0, 1000.0], description: control resumes above
      setpoint.max + depth_margin minus this (m)}
guidance:
  control_period: {type: float, range: [0.01, 10.0], read_only: true, description: 'guidance period:
      the autopilots'' control period (s)'}
  lockstep: {type: bool, read_only: true, description: 'sim-time lockstep: step on each odometry instant
      of the plant'}
  law: {type: str, description: 'guidance law: alos (adaptive LOS, removes a current''s offset) or
      los (plain LOS)'}
  lookahead: {type: float, range: [0.1, 1000.0], description: LOS lookahead distance (m)}
  adaptation_gain: {type: float, range: [0.0, 1.0], description: ALOS crab-angle adaptation gain (rad/(m
      s))}
  switch_distance: {type: float, range: [0.0, 1000.0], description: next leg when the along-track
      distance left is below this (m)}
  dive_angle: {type: float, range: [0.01, 1.5], description: steepest depth ramp along a leg (rad)}
  max_crab: {type: float, range: [0.01, 1.5], description: bound of the crab-angle estimate (rad)}
  capture_distance: {type: float, range: [0.01, 1000.0], description: the crab adapts once the cross-track
      error is within this (m)}
  path_speed: {type: float, range: [0.0, 5.0], description: speed of the legs of a mission/path message
      (m/s)}
  mission_file: {type: str, read_only: true, description: 'mission file (YAML or CSV) flown from the
      start; empty: wait for mission/path'}
  cross_track_warn: {type: float, range: [0.0, 1000.0], description: /diagnostics WARN above this
      cross-track error (m)}

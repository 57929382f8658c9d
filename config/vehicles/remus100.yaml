# Vehicle file: the REMUS 100 of core/remus100.py (Prestero 2001 coefficients), the default
# vehicle of plant_simulator.vehicle.  Every field of Remus100Parameters and ActuatorLimits,
# SI units (the loader refuses any other unit), origin at the centre of buoyancy, FSD axes.
# See docs/vehicles.md for the fields, the switches and how to write your own.
name: remus100
description: REMUS 100, Prestero's (2001) coefficients; neutral trim
parameters:
  mass: {value: 30.48, unit: kg, source: 'Prestero 2001, REMUS vehicle parameters'}
  weight: {value: 299.0, unit: N, source: 'Prestero 2001, REMUS vehicle parameters'}
  buoyancy: {value: 299.0, unit: N, source: 'neutral trim; Prestero 2001 gives 306 N (7 N positive), see net_buoyancy'}
  x_g: {value: 0.0, unit: m, source: 'Prestero 2001, REMUS vehicle parameters'}
  y_g: {value: 0.0, unit: m, source: 'Prestero 2001, REMUS vehicle parameters'}
  z_g: {value: 0.0196, unit: m, source: 'Prestero 2001: centre of gravity below the CB'}
  I_xx: {value: 0.177, unit: kg m^2, source: 'Prestero 2001, REMUS vehicle parameters'}
  I_yy: {value: 3.45, unit: kg m^2, source: 'Prestero 2001, REMUS vehicle parameters'}
  I_zz: {value: 3.45, unit: kg m^2, source: 'Prestero 2001, REMUS vehicle parameters'}
  thrust_deduction: {value: 0.1, unit: '-', source: 'Prasad & Swarup speed model, t_p'}
  X_uu: {value: -1.62, unit: kg/m, source: 'Prestero 2001, REMUS coefficient summary'}
  X_wq: {value: -35.5, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  X_qq: {value: -1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  X_vr: {value: 35.5, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  X_rr: {value: -1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_vv: {value: -131.0, unit: kg/m, source: 'Prestero 2001, REMUS coefficient summary (= Z_ww; some copies print -1.31e3)'}
  Y_rr: {value: 0.632, unit: kg m/rad^2, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_uv: {value: -28.6, unit: kg/m, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_wp: {value: 35.5, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_ur: {value: 5.22, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_pq: {value: 1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_uudr: {value: 9.64, unit: kg/(m rad), source: 'Prestero 2001, REMUS coefficient summary'}
  Z_ww: {value: -131.0, unit: kg/m, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_qq: {value: -0.632, unit: kg m/rad^2, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_uw: {value: -28.6, unit: kg/m, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_uq: {value: -5.22, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_vp: {value: -35.5, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_rp: {value: 1.93, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_uuds: {value: -9.64, unit: kg/(m rad), source: 'Prestero 2001, REMUS coefficient summary'}
  K_pp: {value: -0.0013, unit: kg m^2/rad^2, source: 'Prestero 2001, REMUS coefficient summary (some copies -0.130)'}
  M_ww: {value: 3.18, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  M_qq: {value: -188.0, unit: kg m^2/rad^2, source: 'Prestero 2001, REMUS coefficient summary (some copies use -9.40)'}
  M_uw: {value: 24.0, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  M_uq: {value: -2.0, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  M_vp: {value: -1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  M_rp: {value: 4.86, unit: kg m^2/rad^2, source: 'Prestero 2001, REMUS coefficient summary'}
  M_uuds: {value: -6.15, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  N_vv: {value: -3.18, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  N_rr: {value: -94.0, unit: kg m^2/rad^2, source: 'Prestero 2001, REMUS coefficient summary'}
  N_uv: {value: -24.0, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  N_ur: {value: -2.0, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  N_wp: {value: -1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  N_pq: {value: -4.86, unit: kg m^2/rad^2, source: 'Prestero 2001, REMUS coefficient summary'}
  N_uudr: {value: -6.15, unit: kg/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  X_udot: {value: -0.93, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_vdot: {value: -35.5, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  Y_rdot: {value: 1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_wdot: {value: -35.5, unit: kg, source: 'Prestero 2001, REMUS coefficient summary'}
  Z_qdot: {value: -1.93, unit: kg m/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  K_pdot: {value: -0.0141, unit: kg m^2/rad, source: 'Prestero 2001, REMUS coefficient summary (agrees with M_rp = K_pdot - N_rdot = 4.86)'}
  M_wdot: {value: -1.93, unit: kg m, source: 'Prestero 2001, REMUS coefficient summary'}
  M_qdot: {value: -4.88, unit: kg m^2/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  N_vdot: {value: 1.93, unit: kg m, source: 'Prestero 2001, REMUS coefficient summary'}
  N_rdot: {value: -4.88, unit: kg m^2/rad, source: 'Prestero 2001, REMUS coefficient summary'}
  added_mass_coriolis: {value: true, unit: '-', source: 'Prestero''s combined coefficients include the added-mass Coriolis (Munk) terms; false removes them (X_wq = Z_wdot, ..., M_uw Munk part -(Z_wdot - X_udot))'}
  fin_lift_scale: {value: 1.0, unit: '-', source: 'factor on the fin lift: the control derivatives Y_uudr... and the fin parts of Prestero''s combined Y_uv, Y_ur, N_uv, N_ur, Z_uw, Z_uq, M_uw, M_uq'}
  hull_drag: {value: prestero, unit: '-', source: 'surge drag: prestero (X_uu u|u|) or form (-1/2 rho S C_D u|u|)'}
  water_density: {value: 1026.0, unit: kg/m^3, source: sea water (Fossen 2021)}
  frontal_area: {value: 0.02835, unit: m^2, source: 'pi d^2 / 4 with d = 0.19 m (hull_drag: form)'}
  drag_coefficient: {value: 0.42, unit: '-', source: 'form drag coefficient C_D (hull_drag: form; Fossen 2021 remus100)'}
  propulsion: {value: thrust, unit: '-', source: 'thrust: the command is the thrust, lagged by the actuator; rpm: the command is turned into a shaft speed n that lags, thrust T = a n|n| + b u_r n'}
  propeller_a: {value: 0.18, unit: N/rps^2, source: 'rho D^4 K_T0, D = 0.14 m (Fossen 2021)'}
  propeller_b: {value: -1.11, unit: N/(rps m/s), source: rho D^3 dK_T/dJ x 0.944 wake factor (Fossen 2021)}
  rpm_max: {value: 25.42, unit: rps, source: 1525 rpm (Fossen 2021 remus100)}
  rpm_time_constant: {value: 1.0, unit: s, source: 'shaft-speed lag (propulsion: rpm)'}
actuators:
  fin_max: {value: 0.237, unit: rad, source: 'Prestero 2001: +/- 13.6 deg'}
  fin_rate_max: {value: 0.5, unit: rad/s, source: servo slew limit (assumed)}
  fin_time_constant: {value: 0.1, unit: s, source: first-order servo lag (Fossen 2021 remus100)}
  thrust_min: {value: 0.0, unit: N, source: propeller does not reverse}
  thrust_max: {value: 11.0, unit: N, source: about 2.5 m/s with X_uu}
  thrust_time_constant: {value: 0.5, unit: s, source: first-order thrust lag (assumed)}

# Copyright 2026 The auv_mpc_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""
The coupled nonlinear 6-DOF equations of motion of a REMUS-100-class AUV, compiled.

Equations of motion (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
Control*, 2nd ed. 2021, ch. 6 and 8), body origin at the centre of buoyancy::

    M_RB nu' + C_RB(nu) nu + M_A nu_r' = F_hyd(nu_r) - g(eta) + tau_fins + tau_prop
    eta' = J(eta) nu

with ``nu = [u v w p q r]`` the body velocities over ground (FSD), ``nu_r =
nu - nu_c`` the velocities through the water (constant NED current ``nu_c``,
so ``nu_r' = nu' + [omega x v_c; 0]``), ``eta`` the NED position and ZYX Euler
angles.  ``F_hyd`` is Prestero's (2001) expansion: quadratic cross-flow drag,
body and fin lift (linear in the transverse velocities at a given speed) and the
added-mass Coriolis/Munk terms, which his combined coefficients already contain
(``X_wq = Z_w'``, ``M_uw`` includes the Munk moment ``-(Z_w' - X_u')``...), so no
separate ``C_A`` is added.  Fin forces ``Y_uudr u_r|u_r| delta_r`` etc. (a
positive stern plane pitches the nose down, a positive rudder yaws to port);
propeller: ``(1 - t_p) T`` along x.  Restoring: weight ``W`` at ``r_g``,
buoyancy ``B`` at the origin.  The actuator states (rudder, stern plane,
thrust) are integrated with the vehicle (:mod:`auv_mpc_ros.core.actuators`).

Integration: fixed-step classical RK4, compiled with numba; one
:meth:`~auv_mpc_ros.core.remus100.Remus100Plant.step` is one compiled call over all its
sub-steps.  The coefficients are a :meth:`Remus100Parameters.to_array
<auv_mpc_ros.core.remus100_parameters.Remus100Parameters.to_array>`.
Omitted: propeller torque (``K_prop = -0.543 N m`` in Prestero would heel the
vehicle ~5 deg), fin drag and stall, the free surface, waves.
"""

import math

import numpy as np

from .actuators import actuator_rates, instant_actuators
from .kernels import kernel
from .vehicle import STATE_FIELDS

#: Indices in the integrated array (STATE_FIELDS order, then the shaft speed).
PITCH = STATE_FIELDS.index('pitch')
RUDDER = STATE_FIELDS.index('rudder')
STERN_PLANE = STATE_FIELDS.index('stern_plane')
THRUST = STATE_FIELDS.index('thrust')
N_STATES = len(STATE_FIELDS)
#: Index of the shaft speed (rps) in the integrated array, after the STATE_FIELDS.
RPM = N_STATES
#: Largest |pitch| (rad) the Euler-angle kinematics are trusted to (89 deg).
MAX_PITCH = math.radians(89.0)


@kernel
def rpm_for_thrust(thrust, speed, a, b, rpm_max):
    """Shaft speed n >= 0 (rps) solving ``a n^2 + b speed n = thrust``, clipped to rpm_max."""
    linear = b * speed
    discriminant = max(linear * linear + 4.0 * a * thrust, 0.0)
    return min(max((-linear + math.sqrt(discriminant)) / (2.0 * a), 0.0), rpm_max)


@kernel
def surge_through_water(x, current):
    """Surge velocity through the water (m/s) of state ``x`` in the NED ``current``."""
    c_theta = math.cos(x[4])
    s_theta = math.sin(x[4])
    return x[6] - (math.cos(x[5]) * c_theta * current[0] + math.sin(x[5]) * c_theta * current[1]
                   - s_theta * current[2])


@kernel
def derivative(x, commands, coefficients, mass_inverse, limits, propeller, current, out):
    """
    Write dx/dt of the 16-element state ``x`` (STATE_FIELDS, then shaft speed) into ``out``.

    ``commands`` [thrust N, rudder rad, stern_plane rad]; ``coefficients`` a
    ``Remus100Parameters.to_array()``; ``mass_inverse`` the inverse of
    ``Remus100Parameters.mass_matrix()``; ``limits`` an
    ``ActuatorLimits.to_array()``; ``propeller`` a
    ``Remus100Parameters.propeller_array()``; ``current`` the NED current (m/s).
    With rpm propulsion the thrust is ``a n|n| + b u_r n`` of the shaft speed
    ``x[15]``, which lags behind the speed that would give the commanded thrust.
    """
    (m, weight, buoyancy, x_g, y_g, z_g, i_xx, i_yy, i_zz, t_p,
     X_uu, X_wq, X_qq, X_vr, X_rr,
     Y_vv, Y_rr, Y_uv, Y_wp, Y_ur, Y_pq, Y_uudr,
     Z_ww, Z_qq, Z_uw, Z_uq, Z_vp, Z_rp, Z_uuds,
     K_pp,
     M_ww, M_qq, M_uw, M_uq, M_vp, M_rp, M_uuds,
     N_vv, N_rr, N_uv, N_ur, N_wp, N_pq, N_uudr,
     X_udot, Y_vdot, Y_rdot, Z_wdot, Z_qdot, K_pdot, M_wdot, M_qdot, N_vdot,
     N_rdot) = coefficients
    phi = x[3]
    theta = x[4]
    psi = x[5]
    u = x[6]
    v = x[7]
    w = x[8]
    p = x[9]
    q = x[10]
    r = x[11]
    rudder = x[12]
    stern_plane = x[13]
    thrust = x[14]
    rpm_mode = propeller[0] > 0.5
    c_phi = math.cos(phi)
    s_phi = math.sin(phi)
    c_theta = math.cos(theta)
    s_theta = math.sin(theta)
    c_psi = math.cos(psi)
    s_psi = math.sin(psi)
    # Body-to-NED rotation R = Rz(psi) Ry(theta) Rx(phi).
    r00 = c_psi * c_theta
    r01 = -s_psi * c_phi + c_psi * s_theta * s_phi
    r02 = s_psi * s_phi + c_psi * c_phi * s_theta
    r10 = s_psi * c_theta
    r11 = c_psi * c_phi + s_phi * s_theta * s_psi
    r12 = -c_psi * s_phi + s_theta * s_psi * c_phi
    r20 = -s_theta
    r21 = c_theta * s_phi
    r22 = c_theta * c_phi
    out[0] = r00 * u + r01 * v + r02 * w
    out[1] = r10 * u + r11 * v + r12 * w
    out[2] = r20 * u + r21 * v + r22 * w
    out[3] = p + (q * s_phi + r * c_phi) * s_theta / c_theta
    out[4] = q * c_phi - r * s_phi
    out[5] = (q * s_phi + r * c_phi) / c_theta
    # Current in body axes and the velocities through the water.
    u_c = r00 * current[0] + r10 * current[1] + r20 * current[2]
    v_c = r01 * current[0] + r11 * current[1] + r21 * current[2]
    w_c = r02 * current[0] + r12 * current[1] + r22 * current[2]
    u_r = u - u_c
    v_r = v - v_c
    w_r = w - w_c
    out[RPM] = 0.0
    if rpm_mode:
        rpm = x[RPM]
        thrust = propeller[1] * rpm * abs(rpm) + propeller[2] * u_r * rpm
        wanted = rpm_for_thrust(min(max(commands[0], limits[3]), limits[4]), u_r,
                                propeller[1], propeller[2], propeller[3])
        out[RPM] = (wanted - rpm) / propeller[4]
    # Rigid-body Coriolis-centripetal terms -C_RB(nu) nu = -[m w x (v + w x r_g); ...].
    wxv_x = q * w - r * v
    wxv_y = r * u - p * w
    wxv_z = p * v - q * u
    wxg_x = q * z_g - r * y_g
    wxg_y = r * x_g - p * z_g
    wxg_z = p * y_g - q * x_g
    f_x = -m * (wxv_x + q * wxg_z - r * wxg_y)
    f_y = -m * (wxv_y + r * wxg_x - p * wxg_z)
    f_z = -m * (wxv_z + p * wxg_y - q * wxg_x)
    m_x = -m * (y_g * wxv_z - z_g * wxv_y) - (q * i_zz * r - r * i_yy * q)
    m_y = -m * (z_g * wxv_x - x_g * wxv_z) - (r * i_xx * p - p * i_zz * r)
    m_z = -m * (x_g * wxv_y - y_g * wxv_x) - (p * i_yy * q - q * i_xx * p)
    # Added-mass reaction to the rotating current: -M_A [w x v_c; 0].
    a_x = q * w_c - r * v_c
    a_y = r * u_c - p * w_c
    a_z = p * v_c - q * u_c
    f_x += X_udot * a_x
    f_y += Y_vdot * a_y
    f_z += Z_wdot * a_z
    m_y += M_wdot * a_z
    m_z += N_vdot * a_y
    # Hydrodynamics through the water (Prestero's expansion), fins and propeller.
    uu = u_r * abs(u_r)
    f_x += (X_uu * uu + X_wq * w_r * q + X_qq * q * q + X_vr * v_r * r + X_rr * r * r
            + (1.0 - t_p) * thrust)
    f_y += (Y_vv * v_r * abs(v_r) + Y_rr * r * abs(r) + Y_uv * u_r * v_r + Y_wp * w_r * p
            + Y_ur * u_r * r + Y_pq * p * q + Y_uudr * uu * rudder)
    f_z += (Z_ww * w_r * abs(w_r) + Z_qq * q * abs(q) + Z_uw * u_r * w_r + Z_uq * u_r * q
            + Z_vp * v_r * p + Z_rp * r * p + Z_uuds * uu * stern_plane)
    m_x += K_pp * p * abs(p)
    m_y += (M_ww * w_r * abs(w_r) + M_qq * q * abs(q) + M_uw * u_r * w_r + M_uq * u_r * q
            + M_vp * v_r * p + M_rp * r * p + M_uuds * uu * stern_plane)
    m_z += (N_vv * v_r * abs(v_r) + N_rr * r * abs(r) + N_uv * u_r * v_r + N_ur * u_r * r
            + N_wp * w_r * p + N_pq * p * q + N_uudr * uu * rudder)
    # Restoring forces -g(eta): weight at r_g, buoyancy at the origin.
    net = weight - buoyancy
    f_x -= net * s_theta
    f_y += net * c_theta * s_phi
    f_z += net * c_theta * c_phi
    m_x += y_g * weight * c_theta * c_phi - z_g * weight * c_theta * s_phi
    m_y -= z_g * weight * s_theta + x_g * weight * c_theta * c_phi
    m_z += x_g * weight * c_theta * s_phi + y_g * weight * s_theta
    for i in range(6):
        out[6 + i] = (mass_inverse[i, 0] * f_x + mass_inverse[i, 1] * f_y
                      + mass_inverse[i, 2] * f_z + mass_inverse[i, 3] * m_x
                      + mass_inverse[i, 4] * m_y + mass_inverse[i, 5] * m_z)
    actuator_rates(rudder, stern_plane, thrust, commands, limits, out[12:])
    if rpm_mode:  # the thrust entry is an output of the shaft speed, not a state
        out[THRUST] = 0.0


@kernel
def integrate(x, commands, coefficients, mass_inverse, limits, propeller, current, dt,
              n_steps):
    """
    Advance ``x`` (16 values, see :func:`derivative`) in place by ``n_steps`` RK4 steps of dt.

    Returns the number of steps completed: fewer than ``n_steps`` when the state
    stopped being finite or |pitch| passed :data:`MAX_PITCH` (x then holds the
    last good state).
    """
    n = x.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    stage = np.empty(n)
    for step in range(n_steps):
        instant_actuators(x, RUDDER, STERN_PLANE, THRUST, commands, limits, dt)
        derivative(x, commands, coefficients, mass_inverse, limits, propeller, current, k1)
        for i in range(n):
            stage[i] = x[i] + 0.5 * dt * k1[i]
        derivative(stage, commands, coefficients, mass_inverse, limits, propeller, current, k2)
        for i in range(n):
            stage[i] = x[i] + 0.5 * dt * k2[i]
        derivative(stage, commands, coefficients, mass_inverse, limits, propeller, current, k3)
        for i in range(n):
            stage[i] = x[i] + dt * k3[i]
        derivative(stage, commands, coefficients, mass_inverse, limits, propeller, current, k4)
        finite = True
        for i in range(n):
            stage[i] = x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            finite = finite and math.isfinite(stage[i])
        if not finite or abs(stage[PITCH]) > MAX_PITCH:
            return step
        for i in range(n):
            x[i] = stage[i]
        if propeller[0] > 0.5:
            rpm = x[RPM]
            x[THRUST] = (propeller[1] * rpm * abs(rpm)
                         + propeller[2] * surge_through_water(x, current) * rpm)
    return n_steps

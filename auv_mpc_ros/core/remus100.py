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
Coupled nonlinear 6-DOF model of a REMUS-100-class AUV, written from the equations.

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
:meth:`Remus100Plant.step` is one compiled call over all its sub-steps.
Omitted: propeller torque (``K_prop = -0.543 N m`` in Prestero would heel the
vehicle ~5 deg), fin drag and stall, the free surface, waves.
"""

from dataclasses import astuple, dataclass, field, fields, replace
import math
from typing import Dict, Optional

from numba import njit
import numpy as np

from .actuators import actuator_rates, ActuatorLimits, instant_actuators
from .models import depth_model, LinearModel, NOMINAL_SPEED, steering_model
from .plant_base import FixedStepPlant, PlantDivergedError, SensorNoise
from .vehicle import Commands, STATE_FIELDS, VehicleState

_PRESTERO = 'Prestero 2001, REMUS coefficient summary'
_PRESTERO_VEHICLE = 'Prestero 2001, REMUS vehicle parameters'


def _coefficient(value: float, unit: str, source: str = _PRESTERO, hydro: bool = True):
    return field(default=value, metadata={'unit': unit, 'source': source, 'hydro': hydro})


def _vehicle(value: float, unit: str, source: str = _PRESTERO_VEHICLE):
    return _coefficient(value, unit, source, hydro=False)


def _switch(value, source: str):
    return field(default=value, metadata={'unit': '-', 'source': source, 'hydro': False})


#: Allowed values of the string-valued modelling switches.
SWITCH_CHOICES = {'hull_drag': ('prestero', 'form'), 'propulsion': ('thrust', 'rpm')}


@dataclass(frozen=True)
class Remus100Parameters:
    """
    REMUS 100 parameters in SI units, origin at the centre of buoyancy (FSD axes).

    Each field's metadata holds its unit and source; fields marked ``hydro`` are
    hydrodynamic coefficients (scaled by ``hydrodynamic_scale``).  Names follow
    SNAME: ``Y_uv`` is dY/d(u v), ``Y_vv`` the coefficient of ``v|v|``,
    ``Y_uudr`` of ``u|u| delta_r``, ``Y_rdot`` the added mass dY/dr'.
    """

    mass: float = _vehicle(30.48, 'kg')
    weight: float = _vehicle(299.0, 'N')
    buoyancy: float = _vehicle(
        299.0, 'N', 'neutral trim; Prestero 2001 gives 306 N (7 N positive), see net_buoyancy')
    x_g: float = _vehicle(0.0, 'm')
    y_g: float = _vehicle(0.0, 'm')
    z_g: float = _vehicle(0.0196, 'm', 'Prestero 2001: centre of gravity below the CB')
    I_xx: float = _vehicle(0.177, 'kg m^2')
    I_yy: float = _vehicle(3.45, 'kg m^2')
    I_zz: float = _vehicle(3.45, 'kg m^2')
    thrust_deduction: float = _vehicle(0.1, '-', 'Prasad & Swarup speed model, t_p')
    X_uu: float = _coefficient(-1.62, 'kg/m')
    X_wq: float = _coefficient(-35.5, 'kg/rad')
    X_qq: float = _coefficient(-1.93, 'kg m/rad')
    X_vr: float = _coefficient(35.5, 'kg/rad')
    X_rr: float = _coefficient(-1.93, 'kg m/rad')
    Y_vv: float = _coefficient(-131.0, 'kg/m', _PRESTERO + ' (= Z_ww; some copies print -1.31e3)')
    Y_rr: float = _coefficient(0.632, 'kg m/rad^2')
    Y_uv: float = _coefficient(-28.6, 'kg/m')
    Y_wp: float = _coefficient(35.5, 'kg/rad')
    Y_ur: float = _coefficient(5.22, 'kg/rad')
    Y_pq: float = _coefficient(1.93, 'kg m/rad')
    Y_uudr: float = _coefficient(9.64, 'kg/(m rad)')
    Z_ww: float = _coefficient(-131.0, 'kg/m')
    Z_qq: float = _coefficient(-0.632, 'kg m/rad^2')
    Z_uw: float = _coefficient(-28.6, 'kg/m')
    Z_uq: float = _coefficient(-5.22, 'kg/rad')
    Z_vp: float = _coefficient(-35.5, 'kg/rad')
    Z_rp: float = _coefficient(1.93, 'kg/rad')
    Z_uuds: float = _coefficient(-9.64, 'kg/(m rad)')
    K_pp: float = _coefficient(-1.30e-3, 'kg m^2/rad^2', _PRESTERO + ' (some copies -0.130)')
    M_ww: float = _coefficient(3.18, 'kg')
    M_qq: float = _coefficient(-188.0, 'kg m^2/rad^2', _PRESTERO + ' (some copies use -9.40)')
    M_uw: float = _coefficient(24.0, 'kg')
    M_uq: float = _coefficient(-2.0, 'kg m/rad')
    M_vp: float = _coefficient(-1.93, 'kg m/rad')
    M_rp: float = _coefficient(4.86, 'kg m^2/rad^2')
    M_uuds: float = _coefficient(-6.15, 'kg/rad')
    N_vv: float = _coefficient(-3.18, 'kg')
    N_rr: float = _coefficient(-94.0, 'kg m^2/rad^2')
    N_uv: float = _coefficient(-24.0, 'kg')
    N_ur: float = _coefficient(-2.0, 'kg m/rad')
    N_wp: float = _coefficient(-1.93, 'kg m/rad')
    N_pq: float = _coefficient(-4.86, 'kg m^2/rad^2')
    N_uudr: float = _coefficient(-6.15, 'kg/rad')
    X_udot: float = _coefficient(-0.93, 'kg')
    Y_vdot: float = _coefficient(-35.5, 'kg')
    Y_rdot: float = _coefficient(1.93, 'kg m/rad')
    Z_wdot: float = _coefficient(-35.5, 'kg')
    Z_qdot: float = _coefficient(-1.93, 'kg m/rad')
    K_pdot: float = _coefficient(
        -1.41e-2, 'kg m^2/rad', _PRESTERO + ' (agrees with M_rp = K_pdot - N_rdot = 4.86)')
    M_wdot: float = _coefficient(-1.93, 'kg m')
    M_qdot: float = _coefficient(-4.88, 'kg m^2/rad')
    N_vdot: float = _coefficient(1.93, 'kg m')
    N_rdot: float = _coefficient(-4.88, 'kg m^2/rad')
    # Modelling switches and the coefficients they bring in (not in the compiled array).
    added_mass_coriolis: bool = _switch(
        True, "Prestero's combined coefficients include the added-mass Coriolis (Munk) "
        'terms; false removes them (X_wq = Z_wdot, ..., M_uw Munk part -(Z_wdot - X_udot))')
    fin_lift_scale: float = _vehicle(
        1.0, '-', 'factor on the fin lift: the control derivatives Y_uudr... and the fin '
        "parts of Prestero's combined Y_uv, Y_ur, N_uv, N_ur, Z_uw, Z_uq, M_uw, M_uq")
    hull_drag: str = _switch(
        'prestero', 'surge drag: prestero (X_uu u|u|) or form (-1/2 rho S C_D u|u|)')
    water_density: float = _vehicle(1026.0, 'kg/m^3', 'sea water (Fossen 2021)')
    frontal_area: float = _vehicle(0.02835, 'm^2', 'pi d^2 / 4 with d = 0.19 m (hull_drag: form)')
    drag_coefficient: float = _coefficient(
        0.42, '-', 'form drag coefficient C_D (hull_drag: form; Fossen 2021 remus100)')
    propulsion: str = _switch(
        'thrust', 'thrust: the command is the thrust, lagged by the actuator; rpm: the '
        'command is turned into a shaft speed n that lags, thrust T = a n|n| + b u_r n')
    propeller_a: float = _vehicle(0.18, 'N/rps^2', 'rho D^4 K_T0, D = 0.14 m (Fossen 2021)')
    propeller_b: float = _vehicle(
        -1.11, 'N/(rps m/s)', 'rho D^3 dK_T/dJ x 0.944 wake factor (Fossen 2021)')
    rpm_max: float = _vehicle(25.42, 'rps', '1525 rpm (Fossen 2021 remus100)')
    rpm_time_constant: float = _vehicle(1.0, 's', 'shaft-speed lag (propulsion: rpm)')

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type is bool:
                ok = isinstance(value, bool)
            elif f.type is str:
                ok = value in SWITCH_CHOICES[f.name]
            else:
                ok = (isinstance(value, (int, float)) and not isinstance(value, bool)
                      and math.isfinite(value))
            if not ok:
                choices = SWITCH_CHOICES.get(f.name, 'true or false' if f.type is bool
                                             else 'a finite number')
                raise ValueError(f'vehicle parameter {f.name}: expected {choices}, got {value!r}')
        if not (self.mass > 0.0 and self.weight > 0.0 and self.buoyancy > 0.0
                and min(self.I_xx, self.I_yy, self.I_zz) > 0.0
                and 0.0 <= self.thrust_deduction < 1.0):
            raise ValueError(
                'need mass, weight, buoyancy and inertias > 0 and 0 <= thrust_deduction < 1')
        if self.propulsion == 'rpm' and not (self.propeller_a > 0.0 and self.rpm_max > 0.0
                                             and self.rpm_time_constant > 0.0):
            raise ValueError('propulsion rpm needs propeller_a, rpm_max and rpm_time_constant '
                             '> 0')

    def scaled(self, hydrodynamic_scale: float) -> 'Remus100Parameters':
        """Return a copy with every hydrodynamic coefficient multiplied by the scale (> 0)."""
        if not (math.isfinite(hydrodynamic_scale) and hydrodynamic_scale > 0.0):
            raise ValueError(f'hydrodynamic_scale must be > 0, got {hydrodynamic_scale}')
        if hydrodynamic_scale == 1.0:
            return self
        return replace(self, **{f.name: getattr(self, f.name) * hydrodynamic_scale
                                for f in fields(self) if f.metadata['hydro']})

    def to_array(self) -> np.ndarray:
        """
        Return the coefficients of the equations of motion, as unpacked by the compiled code.

        The values of :data:`EQUATION_FIELDS` with the switches applied: the
        added-mass Coriolis parts taken out of the combined coefficients when
        ``added_mass_coriolis`` is false, the fin derivatives times
        ``fin_lift_scale``, and ``X_uu = -rho S C_D / 2`` for ``hull_drag: form``.
        """
        values = {name: getattr(self, name) for name in EQUATION_FIELDS}
        if not self.added_mass_coriolis:
            for name, part in _added_mass_parts(self).items():
                values[name] -= part
        if self.fin_lift_scale != 1.0:
            change = self.fin_lift_scale - 1.0
            for name, part in _fin_parts(self).items():
                values[name] += change * part
        values['X_uu'] = self.surge_drag_coefficient()
        return np.array([values[name] for name in EQUATION_FIELDS], dtype=float)

    def surge_drag_coefficient(self) -> float:
        """Return the coefficient (kg/m) of ``u_r|u_r|`` in the surge force (negative)."""
        if self.hull_drag == 'form':
            return -0.5 * self.water_density * self.frontal_area * self.drag_coefficient
        return self.X_uu

    def propeller_array(self) -> np.ndarray:
        """Return [rpm mode 0/1, a, b, rpm_max, rpm_time_constant] for the compiled code."""
        return np.array([1.0 if self.propulsion == 'rpm' else 0.0, self.propeller_a,
                         self.propeller_b, self.rpm_max, self.rpm_time_constant])

    def mass_matrix(self) -> np.ndarray:
        """Return M_RB + M_A (6x6, SI) about the origin at the centre of buoyancy."""
        m = self.mass
        x_g, y_g, z_g = self.x_g, self.y_g, self.z_g
        rigid = np.array([
            [m, 0.0, 0.0, 0.0, m * z_g, -m * y_g],
            [0.0, m, 0.0, -m * z_g, 0.0, m * x_g],
            [0.0, 0.0, m, m * y_g, -m * x_g, 0.0],
            [0.0, -m * z_g, m * y_g, self.I_xx, 0.0, 0.0],
            [m * z_g, 0.0, -m * x_g, 0.0, self.I_yy, 0.0],
            [-m * y_g, m * x_g, 0.0, 0.0, 0.0, self.I_zz]])
        added = -np.array([
            [self.X_udot, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.0, self.Y_vdot, 0.0, 0.0, 0.0, self.Y_rdot],
            [0.0, 0.0, self.Z_wdot, 0.0, self.Z_qdot, 0.0],
            [0.0, 0.0, 0.0, self.K_pdot, 0.0, 0.0],
            [0.0, 0.0, self.M_wdot, 0.0, self.M_qdot, 0.0],
            [0.0, self.N_vdot, 0.0, 0.0, 0.0, self.N_rdot]])
        return rigid + added

    def trim_thrust(self, speed: float) -> float:
        """Return the propeller thrust (N) that balances surge drag at ``speed`` (m/s)."""
        return -self.surge_drag_coefficient() * speed * abs(speed) / (1.0 - self.thrust_deduction)

    def propeller_thrust(self, rpm: float, speed: float) -> float:
        """Return the thrust ``a n|n| + b u n`` (N) at shaft speed ``rpm`` (rps) and ``speed``."""
        return self.propeller_a * rpm * abs(rpm) + self.propeller_b * speed * rpm

    def propeller_rpm(self, thrust: float, speed: float) -> float:
        """Return the shaft speed (rps, in [0, rpm_max]) that gives ``thrust`` (N) at ``speed``."""
        return _rpm_for_thrust(thrust, speed, self.propeller_a, self.propeller_b, self.rpm_max)

    def top_speed(self) -> float:
        """
        Return the surge speed (m/s) at which the propeller at ``rpm_max`` balances the drag.

        Only for ``propulsion: rpm``: the root of ``(1 - t_p)(a n^2 + b u n) = -X_uu u^2``.
        """
        drag = -self.surge_drag_coefficient() / (1.0 - self.thrust_deduction)
        n = self.rpm_max
        linear = -self.propeller_b * n
        constant = self.propeller_a * n * n
        if drag <= 0.0:
            raise ValueError('top_speed needs a positive surge drag')
        return (-linear + math.sqrt(linear * linear + 4.0 * drag * constant)) / (2.0 * drag)

    def max_thrust(self) -> float:
        """Return the propeller thrust (N) at ``rpm_max`` and the :meth:`top_speed` (rpm)."""
        return self.propeller_thrust(self.rpm_max, self.top_speed())


#: Fields of :class:`Remus100Parameters` that enter the compiled equations, in array order.
EQUATION_FIELDS = tuple(f.name for f in fields(Remus100Parameters))[
    :[f.name for f in fields(Remus100Parameters)].index('N_rdot') + 1]


def _added_mass_parts(p: Remus100Parameters) -> Dict[str, float]:
    """Added-mass Coriolis (Munk) parts of Prestero's combined coefficients (his eq. 3.x)."""
    return {
        'X_wq': p.Z_wdot, 'X_qq': p.Z_qdot, 'X_vr': -p.Y_vdot, 'X_rr': -p.Y_rdot,
        'Y_ur': p.X_udot, 'Y_wp': -p.Z_wdot, 'Y_pq': -p.Z_qdot,
        'Z_uq': -p.X_udot, 'Z_vp': p.Y_vdot, 'Z_rp': p.Y_rdot,
        'M_uw': -(p.Z_wdot - p.X_udot), 'M_uq': -p.Z_qdot, 'M_vp': -p.Y_rdot,
        'M_rp': p.K_pdot - p.N_rdot,
        'N_uv': -(p.X_udot - p.Y_vdot), 'N_ur': p.Y_rdot, 'N_wp': p.Z_qdot,
        'N_pq': -(p.K_pdot - p.M_qdot)}


def _fin_parts(p: Remus100Parameters) -> Dict[str, float]:
    """
    Fin parts of the coefficients, from the fin lift ``L = Y_uudr`` and arm ``x_fin``.

    Prestero's fin terms: ``Y_uvf = -L``, ``Y_urf = -L x_fin = -N_uudr``,
    ``N_urf = -L x_fin^2``, and the same for the stern planes; ``fin_lift_scale``
    scales them all, so a weaker fin also damps less.
    """
    parts = {'Y_uudr': p.Y_uudr, 'N_uudr': p.N_uudr, 'Z_uuds': p.Z_uuds, 'M_uuds': p.M_uuds,
             'Y_uv': -p.Y_uudr, 'Y_ur': -p.N_uudr, 'N_uv': -p.N_uudr,
             'Z_uw': p.Z_uuds, 'Z_uq': p.M_uuds, 'M_uw': p.M_uuds}
    parts['N_ur'] = -p.N_uudr ** 2 / p.Y_uudr if p.Y_uudr != 0.0 else 0.0
    parts['M_uq'] = p.M_uuds ** 2 / p.Z_uuds if p.Z_uuds != 0.0 else 0.0
    return parts


def parameter_table(parameters: Remus100Parameters = Remus100Parameters()) -> str:
    """Return a markdown table of every parameter with its value, unit and source."""
    lines = ['| parameter | value | unit | source |', '|---|---|---|---|']
    for f in fields(parameters):
        value = getattr(parameters, f.name)
        shown = f'{value:g}' if f.type is float else str(value).lower()
        lines.append(f'| {f.name} | {shown} | {f.metadata["unit"]} | {f.metadata["source"]} |')
    return '\n'.join(lines)


_NORTH, _EAST, _DOWN, _ROLL, _PITCH, _YAW = range(6)
_RUDDER = STATE_FIELDS.index('rudder')
_STERN_PLANE = STATE_FIELDS.index('stern_plane')
_THRUST = STATE_FIELDS.index('thrust')
_N_STATES = len(STATE_FIELDS)
#: Index of the shaft speed (rps) in the integrated array, after the STATE_FIELDS.
_RPM = _N_STATES
#: Largest |pitch| (rad) the Euler-angle kinematics are trusted to (89 deg).
MAX_PITCH = math.radians(89.0)


@njit(cache=True)
def _rpm_for_thrust(thrust, speed, a, b, rpm_max):
    """Shaft speed n >= 0 (rps) solving ``a n^2 + b speed n = thrust``, clipped to rpm_max."""
    linear = b * speed
    discriminant = max(linear * linear + 4.0 * a * thrust, 0.0)
    return min(max((-linear + math.sqrt(discriminant)) / (2.0 * a), 0.0), rpm_max)


@njit(cache=True)
def _surge_through_water(x, current):
    """Surge velocity through the water (m/s) of state ``x`` in the NED ``current``."""
    c_theta = math.cos(x[4])
    s_theta = math.sin(x[4])
    return x[6] - (math.cos(x[5]) * c_theta * current[0] + math.sin(x[5]) * c_theta * current[1]
                   - s_theta * current[2])


@njit(cache=True)
def derivative(x, commands, coefficients, mass_inverse, limits, propeller, current, out):
    """
    Write dx/dt of the 16-element state ``x`` (STATE_FIELDS, then shaft speed) into ``out``.

    ``commands`` [thrust N, rudder rad, stern_plane rad]; ``coefficients`` a
    :meth:`Remus100Parameters.to_array`; ``mass_inverse`` the inverse of
    :meth:`Remus100Parameters.mass_matrix`; ``limits`` an
    :meth:`ActuatorLimits.to_array`; ``propeller`` a
    :meth:`Remus100Parameters.propeller_array`; ``current`` the NED current (m/s).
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
    out[_RPM] = 0.0
    if rpm_mode:
        rpm = x[_RPM]
        thrust = propeller[1] * rpm * abs(rpm) + propeller[2] * u_r * rpm
        wanted = _rpm_for_thrust(min(max(commands[0], limits[3]), limits[4]), u_r,
                                 propeller[1], propeller[2], propeller[3])
        out[_RPM] = (wanted - rpm) / propeller[4]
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
        out[_THRUST] = 0.0


@njit(cache=True)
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
        instant_actuators(x, _RUDDER, _STERN_PLANE, _THRUST, commands, limits, dt)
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
        if not finite or abs(stage[_PITCH]) > MAX_PITCH:
            return step
        for i in range(n):
            x[i] = stage[i]
        if propeller[0] > 0.5:
            rpm = x[_RPM]
            x[_THRUST] = (propeller[1] * rpm * abs(rpm)
                          + propeller[2] * _surge_through_water(x, current) * rpm)
    return n_steps


@dataclass(frozen=True)
class OceanCurrent:
    """
    Constant ocean current: horizontal speed (m/s) flowing towards ``direction``.

    ``direction`` is in rad clockwise from north; ``vertical`` (m/s) positive down.
    """

    speed: float = 0.0
    direction: float = 0.0
    vertical: float = 0.0

    def __post_init__(self):
        if not all(math.isfinite(value) for value in astuple(self)) or self.speed < 0.0:
            raise ValueError(f'current needs finite values and speed >= 0, got {self}')

    def ned(self) -> np.ndarray:
        """Return the current velocity (m/s) in NED."""
        return np.array([self.speed * math.cos(self.direction),
                         self.speed * math.sin(self.direction), self.vertical])


class Remus100Plant(FixedStepPlant):
    """
    The nonlinear 6-DOF REMUS 100 with actuator dynamics, current and sensor noise.

    :param dt: RK4 step (s).
    :param parameters: vehicle and hydrodynamic parameters (before scaling).
    :param limits: actuator limits and time constants.
    :param current: constant ocean current.
    :param noise: sensor noise for :meth:`measure`; default none.
    :param hydrodynamic_scale: multiplies every hydrodynamic coefficient
        (added mass, damping, lift, fin lift) for robustness studies.
    """

    def __init__(self, dt: float = 0.01, parameters: Remus100Parameters = Remus100Parameters(),
                 limits: ActuatorLimits = ActuatorLimits(),
                 current: OceanCurrent = OceanCurrent(), noise: Optional[SensorNoise] = None,
                 hydrodynamic_scale: float = 1.0):
        super().__init__(dt, noise if noise is not None else SensorNoise())
        self.parameters = parameters.scaled(hydrodynamic_scale)
        self.limits = limits
        self.current = current
        self._coefficients = self.parameters.to_array()
        self._propeller = self.parameters.propeller_array()
        self._mass_inverse = np.linalg.inv(self.parameters.mass_matrix())
        self._limit_values = limits.to_array()
        self._current_ned = current.ned()
        self._commands = np.zeros(3)
        #: The integrated array: the state, then the shaft speed (rps; 0 unless rpm propulsion).
        self._integrated = np.zeros(_N_STATES + 1)
        # Load the compiled integrator now (zero steps on a scratch state): numba's one-off
        # cache load (~0.2 s a process) then never lands in the first step of a timed run.
        integrate(self._integrated.copy(), self._commands, self._coefficients,
                  self._mass_inverse, self._limit_values, self._propeller, self._current_ned,
                  self.dt, 0)

    def reset(self, initial: VehicleState) -> None:
        """Restart at ``initial``; with rpm propulsion the shaft turns to give its thrust."""
        super().reset(initial)
        self._integrated[_RPM] = self._rpm_of(self._x)

    def _rpm_of(self, x: np.ndarray) -> float:
        if self.parameters.propulsion != 'rpm':
            return 0.0
        speed = _surge_through_water(x, self._current_ned)
        return self.parameters.propeller_rpm(x[_THRUST], speed)

    def trim_thrust(self, speed: float) -> float:
        """Return the thrust (N) that holds surge ``speed`` (m/s) in still water."""
        return self.parameters.trim_thrust(speed)

    def derivative(self, state: VehicleState, commands: Commands) -> np.ndarray:
        """Return d(state)/dt (array in STATE_FIELDS order) for ``commands``."""
        x = np.append(state.to_array(), 0.0)
        x[_RPM] = self._rpm_of(x)
        out = np.empty(_N_STATES + 1)
        derivative(x, _command_array(commands), self._coefficients, self._mass_inverse,
                   self._limit_values, self._propeller, self._current_ned, out)
        return out[:_N_STATES]

    def _advance(self, commands: Commands, n_steps: int) -> None:
        self._commands[0] = commands.thrust
        self._commands[1] = commands.rudder
        self._commands[2] = commands.stern_plane
        integrated = self._integrated
        integrated[:_N_STATES] = self._x
        done = integrate(integrated, self._commands, self._coefficients, self._mass_inverse,
                         self._limit_values, self._propeller, self._current_ned, self.dt,
                         n_steps)
        self._x[:] = integrated[:_N_STATES]
        if done < n_steps:
            self._steps += done
            raise PlantDivergedError(
                f'remus100 left the valid state region at t = {self.time:.2f} s '
                f'(non-finite state or |pitch| > 89 deg): {self.state}')


def _command_array(commands: Commands) -> np.ndarray:
    return np.array([commands.thrust, commands.rudder, commands.stern_plane])


#: Per subsystem: the paper's model and the vehicle-state fields of its states and input.
_SUBSYSTEMS = {
    'steering': (steering_model, ('v', 'r', 'yaw'), 'rudder'),
    'depth': (depth_model, ('w', 'q', 'down', 'pitch'), 'stern_plane'),
}


def linearise(plant: Remus100Plant, speed: float = NOMINAL_SPEED,
              relative_step: float = 1e-7) -> Dict[str, LinearModel]:
    """
    Linearise ``plant`` about straight-and-level flight at ``speed`` by central differences.

    The fins are taken as the inputs (their actuator lag is left out, as in the
    paper).  Returns ``{'steering': [v, r, psi] <- rudder, 'depth': [w, q, z,
    theta] <- stern plane}`` as continuous-time :class:`LinearModel` with the
    state names of :mod:`auv_mpc_ros.core.models`.  With positive buoyancy the
    point is not an exact equilibrium (w' ~ (W - B)/(m - Z_w') there); the
    Jacobian is still the local linear model.

    :param plant: the plant (its parameters, scale and current are used).
    :param speed: surge speed of the operating point (m/s).
    :param relative_step: central-difference step per unit of the variable.
    """
    trim = VehicleState(u=speed, thrust=plant.trim_thrust(speed)).to_array()
    commands = Commands(thrust=plant.trim_thrust(speed))
    models = {}
    for name, (paper_model, state_fields, input_field) in _SUBSYSTEMS.items():
        paper = paper_model()
        rows = [STATE_FIELDS.index(f) for f in state_fields]
        columns = rows + [STATE_FIELDS.index(input_field)]
        jacobian = np.zeros((len(rows), len(columns)))
        for j, column in enumerate(columns):
            step = relative_step * max(1.0, abs(trim[column]))
            plus = trim.copy()
            minus = trim.copy()
            plus[column] += step
            minus[column] -= step
            rate_plus = plant.derivative(VehicleState.from_array(plus), commands)
            rate_minus = plant.derivative(VehicleState.from_array(minus), commands)
            jacobian[:, j] = (rate_plus[rows] - rate_minus[rows]) / (2.0 * step)
        models[name] = LinearModel(
            A=jacobian[:, :-1], B=jacobian[:, -1:], C=paper.C, state_names=paper.state_names,
            input_name=paper.input_name, output_name=paper.output_name,
            state_units=paper.state_units, input_unit=paper.input_unit,
            description=f'{name} of remus100 linearised at {speed} m/s')
    return models


def comparison_table(models: Dict[str, LinearModel]) -> str:
    """
    Return a markdown table comparing linearised A, B entries with the paper's.

    One row per nonzero entry of either model: paper value, remus100 value and
    their ratio.  ``models`` is the output of :func:`linearise`.
    """
    lines = ['| model | entry | paper | remus100 | ratio |', '|---|---|---|---|---|']
    for name, (paper_model, _, _) in _SUBSYSTEMS.items():
        paper = paper_model()
        ours = models[name]
        for matrix in ('A', 'B'):
            theirs_m = getattr(paper, matrix)
            ours_m = getattr(ours, matrix)
            for (i, j), theirs in np.ndenumerate(theirs_m):
                mine = ours_m[i, j]
                if abs(theirs) < 1e-9 and abs(mine) < 1e-3:
                    continue
                ratio = f'{mine / theirs:.2f}' if abs(theirs) > 1e-9 else '-'
                lines.append(f'| {name} | {matrix}[{i + 1},{j + 1}] | {theirs:.4g} '
                             f'| {mine:.4g} | {ratio} |')
        eig_paper = ', '.join(_format_complex(e) for e in np.sort_complex(paper.eigenvalues()))
        eig_ours = ', '.join(_format_complex(e) for e in np.sort_complex(ours.eigenvalues()))
        lines.append(f'| {name} | eigenvalues | {eig_paper} | {eig_ours} | |')
    return '\n'.join(lines)


def _format_complex(value: complex) -> str:
    if abs(value.imag) < 1e-9:
        return f'{value.real:.3f}'
    return f'{value.real:.3f}{value.imag:+.3f}i'

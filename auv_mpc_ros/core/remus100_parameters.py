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
The parameters of a REMUS-100-class AUV: vehicle data and Prestero's hydrodynamic coefficients.

:class:`Remus100Parameters` holds every number of the 6-DOF model of
:mod:`auv_mpc_ros.core.remus100_dynamics` in SI units, each with its unit and
source (Prestero 2001, Fossen 2021); the vehicle files of ``config/vehicles/``
give their values (:mod:`auv_mpc_ros.core.vehicle_file`).  The modelling
switches (added-mass Coriolis terms, fin lift scale, hull drag, propulsion) are
applied by :meth:`Remus100Parameters.to_array`, the coefficients the compiled
equations read.
"""

from dataclasses import dataclass, field, fields, replace
import math
from typing import Dict

import numpy as np

from .remus100_dynamics import rpm_for_thrust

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
        return rpm_for_thrust(thrust, speed, self.propeller_a, self.propeller_b, self.rpm_max)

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

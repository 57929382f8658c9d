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
Actuator limits and dynamics of the fins (rudder, stern planes) and the propeller.

Fins: saturation at +/- ``fin_max``, a first-order lag of ``fin_time_constant``
whose rate is clipped to ``fin_rate_max`` (a servo slew limit).  Propeller:
thrust (N) limited to [``thrust_min``, ``thrust_max``] with a first-order lag.
The compiled :func:`actuator_rates` is the one implementation of these dynamics,
shared by the integrators; a time constant of 0 means the actuator follows its
saturated command at once, still rate-limited (see :func:`instant_actuators`).
"""

from dataclasses import astuple, dataclass
import math
from typing import Dict, Tuple

import numpy as np

from .kernels import kernel
from .vehicle import Commands

#: Order of :meth:`ActuatorLimits.to_array`, as read by the compiled code.
LIMIT_FIELDS = ('fin_max', 'fin_rate_max', 'fin_time_constant',
                'thrust_min', 'thrust_max', 'thrust_time_constant')


@dataclass(frozen=True)
class ActuatorLimits:
    """
    Limits and time constants of the actuators (SI: rad, rad/s, s, N).

    Defaults are REMUS 100 values: fins +/- 13.6 deg (Prestero 2001), 0.1 s
    servo lag, thrust 0..11 N (about 2.5 m/s with Prestero's drag).
    ``fin_rate_max`` may be ``inf`` (no slew limit).
    """

    fin_max: float = 0.237
    fin_rate_max: float = 0.5
    fin_time_constant: float = 0.1
    thrust_min: float = 0.0
    thrust_max: float = 11.0
    thrust_time_constant: float = 0.5

    def __post_init__(self):
        if not (math.isfinite(self.fin_max) and self.fin_max > 0.0):
            raise ValueError(f'actuators.fin_max must be > 0 rad, got {self.fin_max}')
        if not self.fin_rate_max > 0.0:
            raise ValueError(f'actuators.fin_rate_max must be > 0 rad/s, got {self.fin_rate_max}')
        for name in ('fin_time_constant', 'thrust_time_constant'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'actuators.{name} must be >= 0 s, got {value}')
        if not (math.isfinite(self.thrust_min) and math.isfinite(self.thrust_max)
                and self.thrust_min < self.thrust_max):
            raise ValueError(
                'actuators.thrust_min < thrust_max must hold, got '
                f'{self.thrust_min}, {self.thrust_max}')

    def saturate(self, commands: Commands) -> Commands:
        """Return the commands clipped to the fin and thrust limits (no dynamics)."""
        return Commands(
            thrust=min(max(commands.thrust, self.thrust_min), self.thrust_max),
            rudder=min(max(commands.rudder, -self.fin_max), self.fin_max),
            stern_plane=min(max(commands.stern_plane, -self.fin_max), self.fin_max))

    def command_ranges(self) -> Dict[str, Tuple[float, float]]:
        """Return the (low, high) command range of each axis (N for speed, rad for the fins)."""
        return {'speed': (self.thrust_min, self.thrust_max),
                'steering': (-self.fin_max, self.fin_max),
                'depth': (-self.fin_max, self.fin_max)}

    def to_array(self) -> np.ndarray:
        """Return the limits as a float array in the order of :data:`LIMIT_FIELDS`."""
        return np.array(astuple(self), dtype=float)


@kernel
def _clip(value, low, high):
    return min(max(value, low), high)


@kernel
def actuator_rates(rudder, stern_plane, thrust, commands, limits, out):
    """
    Write the time derivatives of (rudder, stern_plane, thrust) into ``out``.

    ``commands`` is [thrust N, rudder rad, stern_plane rad], ``limits`` an
    :meth:`ActuatorLimits.to_array`.  An actuator with a zero time constant has
    a zero rate here: :func:`instant_actuators` moves it between steps.
    """
    fin_max = limits[0]
    fin_rate_max = limits[1]
    fin_tau = limits[2]
    thrust_tau = limits[5]
    out[0] = 0.0
    out[1] = 0.0
    out[2] = 0.0
    if fin_tau > 0.0:
        out[0] = _clip((_clip(commands[1], -fin_max, fin_max) - rudder) / fin_tau,
                       -fin_rate_max, fin_rate_max)
        out[1] = _clip((_clip(commands[2], -fin_max, fin_max) - stern_plane) / fin_tau,
                       -fin_rate_max, fin_rate_max)
    if thrust_tau > 0.0:
        out[2] = (_clip(commands[0], limits[3], limits[4]) - thrust) / thrust_tau


@kernel
def instant_actuators(x, i_rudder, i_stern_plane, i_thrust, commands, limits, dt):
    """
    Move the zero-lag actuators of state ``x`` to their saturated commands, in place.

    Fins are still slew-limited to ``fin_rate_max * dt`` per step of ``dt`` seconds.
    """
    fin_max = limits[0]
    max_move = limits[1] * dt
    if limits[2] <= 0.0:
        x[i_rudder] += _clip(_clip(commands[1], -fin_max, fin_max) - x[i_rudder],
                             -max_move, max_move)
        x[i_stern_plane] += _clip(_clip(commands[2], -fin_max, fin_max) - x[i_stern_plane],
                                  -max_move, max_move)
    if limits[5] <= 0.0:
        x[i_thrust] = _clip(commands[0], limits[3], limits[4])

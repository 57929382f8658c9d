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
The steepest steady descent of a 6-DOF vehicle, and the time bound of a depth change it sets.

A dive cannot go down faster, for long, than the steepest steady flight the
vehicle can hold at its speed: pitch at the autopilot's limit (20 deg), or, if
the stern plane cannot hold that, at the pitch its fin holds at full
deflection (about 10 deg on the pitch-stable REMUS-100 variant with half the
fin lift).  Steady flight is the root of the surge, heave and pitch equations
(u' = w' = q' = 0, q = 0) of the nonlinear plant; the descent rate is the
NED down velocity there, -u sin(theta) + w cos(theta).  The time to descend a
depth change at that rate is a lower bound of the time any autopilot needs
(the pitch-over and level-off only add to it).
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy.optimize import fsolve

from .remus100 import Remus100Plant
from .vehicle import Commands, STATE_FIELDS, VehicleState

_U, _W, _Q = (STATE_FIELDS.index(name) for name in ('u', 'w', 'q'))
#: Residual (m/s^2, rad/s^2) under which a steady flight is accepted.
_TOLERANCE = 1e-8


@dataclass(frozen=True)
class SteadyDescent:
    """
    The steepest steady descent: pitch (rad, negative nose down), stern plane (rad), heave w.

    ``rate`` is the descent rate (m/s, down), ``fin_limited`` tells whether the
    stern plane (not the pitch limit) sets it.
    """

    pitch: float
    stern_plane: float
    w: float
    thrust: float
    rate: float
    fin_limited: bool

    def time_bound(self, depth_change: float) -> float:
        """Return the time (s) to descend ``depth_change`` m at ``rate``."""
        return abs(depth_change) / self.rate


def _steady(plant: Remus100Plant, speed: float, pitch: float, stern_plane: float,
            w: float, thrust: float) -> np.ndarray:
    state = VehicleState(pitch=pitch, u=speed, w=w, stern_plane=stern_plane, thrust=thrust)
    rates = plant.derivative(state, Commands(thrust=thrust, stern_plane=stern_plane))
    return rates[[_U, _W, _Q]]


def steepest_descent(plant: Remus100Plant, speed: float, pitch_max: float,
                     fin_max: float) -> SteadyDescent:
    """
    Find the steepest steady descent of ``plant`` at ``speed`` (m/s, still water).

    :param pitch_max: the autopilot's pitch limit (rad).
    :param fin_max: the stern plane's deflection limit (rad).
    Raises ValueError if no steady flight is found.
    """
    thrust0 = plant.trim_thrust(speed)

    def at_pitch(x):
        return _steady(plant, speed, -pitch_max, x[0], x[1], x[2])
    solution, info, found, _ = fsolve(at_pitch, [0.5 * fin_max, 0.0, thrust0], full_output=True)
    fin_limited = not (found == 1 and abs(solution[0]) <= fin_max)
    if not fin_limited:
        stern_plane, (w, thrust), pitch = solution[0], solution[1:], -pitch_max
    else:
        def at_fin(x):
            return _steady(plant, speed, x[0], fin_max, x[1], x[2])
        solution, info, found, _ = fsolve(at_fin, [-0.5 * pitch_max, 0.0, thrust0],
                                          full_output=True)
        pitch, (w, thrust), stern_plane = solution[0], solution[1:], fin_max
    if found != 1 or np.abs(info['fvec']).max() > _TOLERANCE:
        raise ValueError(f'no steady descent found at {speed} m/s')
    rate = -speed * math.sin(pitch) + w * math.cos(pitch)
    return SteadyDescent(float(pitch), float(stern_plane), float(w), float(thrust),
                         float(rate), fin_limited)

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
Vehicle state, actuator commands, set points and the plant interface.

Marine conventions throughout (Fossen/SNAME): NED world frame (x north, y east,
z down), body frame forward-starboard-down, Euler angles roll-pitch-yaw (ZYX),
heading ``yaw`` positive clockwise from north, pitch positive nose-up, depth
``down`` positive below the surface.  ROS frames (ENU/FLU) are converted in
:mod:`auv_mpc_ros.core.frames`, never here.
"""

from dataclasses import dataclass, fields
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class VehicleState:
    """
    Full vehicle state in SI units.

    Position (m, NED), Euler angles (rad), body linear velocities (m/s, FSD),
    body angular rates (rad/s), and the actual actuator states: rudder and stern
    plane deflections (rad) and propeller thrust (N) after lag and limits.
    """

    north: float = 0.0
    east: float = 0.0
    down: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    u: float = 0.0
    v: float = 0.0
    w: float = 0.0
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0
    rudder: float = 0.0
    stern_plane: float = 0.0
    thrust: float = 0.0

    def to_array(self) -> np.ndarray:
        """State as a float array in the field order of :data:`STATE_FIELDS`."""
        # Not dataclasses.astuple: it deep-copies every field (a tenth of a lockstep step).
        return np.array([getattr(self, name) for name in STATE_FIELDS], dtype=float)

    @classmethod
    def from_array(cls, values) -> 'VehicleState':
        """Build a state from an array in the order of :data:`STATE_FIELDS`."""
        values = np.asarray(values, dtype=float)
        if values.shape != (len(STATE_FIELDS),):
            raise ValueError(
                f'expected {len(STATE_FIELDS)} values {STATE_FIELDS}, got shape {values.shape}')
        return cls(*values.tolist())

    def is_finite(self) -> bool:
        """Tell whether every field is a finite number."""
        return bool(np.all(np.isfinite(self.to_array())))


#: Field names of :class:`VehicleState`, in array order.
STATE_FIELDS = tuple(f.name for f in fields(VehicleState))


@dataclass(frozen=True)
class Commands:
    """Actuator commands: propeller thrust (N), rudder and stern plane angles (rad)."""

    thrust: float = 0.0
    rudder: float = 0.0
    stern_plane: float = 0.0


@dataclass(frozen=True)
class Setpoints:
    """Autopilot set points: speed u (m/s), heading (rad, clockwise from north), depth (m)."""

    speed: float
    heading: float
    depth: float


class Plant(Protocol):
    """
    What the simulators need of a vehicle plant.

    ``step`` holds ``commands`` for ``duration`` seconds (a whole number of the
    plant's integration steps ``dt``) and returns the true state at the end.
    ``measure`` returns the state as the sensors report it (seeded noise, if any).
    """

    dt: float

    @property
    def time(self) -> float:
        """Seconds of simulation since the last reset."""

    @property
    def state(self) -> VehicleState:
        """Return the true state now."""

    def reset(self, initial: VehicleState) -> None:
        """Restart at ``initial`` with time 0 and the noise generator re-seeded."""

    def step(self, commands: Commands, duration: float) -> VehicleState:
        """Integrate ``duration`` seconds with ``commands`` held; return the true state."""

    def measure(self) -> VehicleState:
        """State as measured now (true state plus sensor noise)."""

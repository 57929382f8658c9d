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
What the vehicle plants share: fixed-step time keeping and seeded sensor noise.

A plant keeps its true state as a float array in the order of
:data:`~auv_mpc_ros.core.vehicle.STATE_FIELDS` and advances it in whole
integration steps; :class:`FixedStepPlant` does the bookkeeping so that the
concrete plants only provide ``_advance(commands, n_steps)``.
"""

from abc import ABC, abstractmethod
from dataclasses import dataclass
import math

import numpy as np

from .vehicle import Commands, STATE_FIELDS, VehicleState

#: Relative tolerance for a step duration to count as a whole number of steps.
_STEP_TOLERANCE = 1e-9

_NOISE_GROUPS = {
    'position': ('north', 'east', 'down'),
    'angle': ('roll', 'pitch', 'yaw'),
    'linear_velocity': ('u', 'v', 'w'),
    'angular_velocity': ('p', 'q', 'r'),
}


class PlantDivergedError(RuntimeError):
    """The integration left the valid region of the model (non-finite, or |pitch| near 90 deg)."""


@dataclass(frozen=True)
class NoiseStd:
    """Standard deviations of the additive Gaussian sensor noise (m, rad, m/s, rad/s)."""

    position: float = 0.0
    angle: float = 0.0
    linear_velocity: float = 0.0
    angular_velocity: float = 0.0

    def __post_init__(self):
        for name in _NOISE_GROUPS:
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'noise {name}_std must be finite and >= 0, got {value}')

    def per_field(self) -> np.ndarray:
        """Return the std of every :data:`STATE_FIELDS` entry (actuators are noise-free)."""
        std = np.zeros(len(STATE_FIELDS))
        for group, names in _NOISE_GROUPS.items():
            for name in names:
                std[STATE_FIELDS.index(name)] = getattr(self, group)
        return std


class SensorNoise:
    """
    Additive Gaussian noise on the published state, from a seeded numpy Generator.

    :param std: noise standard deviations per group of fields.
    :param seed: generator seed; :meth:`reseed` restarts the same sequence.
    """

    def __init__(self, std: NoiseStd = NoiseStd(), seed: int = 0):
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f'seed must be a non-negative integer, got {seed!r}')
        self._std = std.per_field()
        self._active = bool(np.any(self._std > 0.0))
        self._seed = int(seed)
        self._rng = np.random.default_rng(self._seed)

    @property
    def seed(self) -> int:
        """Return the seed of the generator."""
        return self._seed

    def reseed(self) -> None:
        """Restart the noise sequence from the seed."""
        self._rng = np.random.default_rng(self._seed)

    @property
    def active(self) -> bool:
        """Return True when some standard deviation is positive."""
        return self._active

    def apply(self, values: np.ndarray) -> np.ndarray:
        """Return ``values`` (a state array) plus one draw of noise; no draw when all std are 0."""
        if not self._active:
            return values.copy()
        return values + self._std * self._rng.standard_normal(values.shape[0])


class FixedStepPlant(ABC):
    """
    Base of the plants: time in whole steps of ``dt``, true state array, noisy measurement.

    Subclasses implement ``_advance(commands, n_steps)``, which integrates the
    array ``self._x`` in place with ``commands`` held for ``n_steps`` steps.

    :param dt: integration step (s).
    :param noise: sensor noise model used by :meth:`measure`.
    """

    def __init__(self, dt: float, noise: SensorNoise):
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f'integration step dt must be a positive number of seconds, got {dt}')
        self.dt = float(dt)
        self._noise = noise
        self._x = np.zeros(len(STATE_FIELDS))
        self._steps = 0
        # The VehicleState of self._x, built on demand and dropped when _x changes.
        self._state = None

    @property
    def time(self) -> float:
        """Return the simulated seconds since the last reset."""
        return self._steps * self.dt

    @property
    def state(self) -> VehicleState:
        """Return the true state now."""
        if self._state is None:
            self._state = VehicleState.from_array(self._x)
        return self._state

    def reset(self, initial: VehicleState) -> None:
        """Restart at ``initial`` with time 0 and the noise generator re-seeded."""
        values = initial.to_array()
        if not np.all(np.isfinite(values)):
            raise ValueError(f'initial state has non-finite fields: {initial}')
        self._x = values
        self._state = None
        self._steps = 0
        self._noise.reseed()

    def steps_in(self, duration: float) -> int:
        """Return the integration steps in ``duration`` s; ValueError unless whole and > 0."""
        n_steps = round(duration / self.dt)
        if n_steps < 1 or abs(n_steps * self.dt - duration) > _STEP_TOLERANCE * max(1.0, duration):
            raise ValueError(
                f'duration {duration} s is not a positive whole number of steps dt = {self.dt} s')
        return n_steps

    def step(self, commands: Commands, duration: float) -> VehicleState:
        """Integrate ``duration`` seconds with ``commands`` held; return the true state."""
        command_values = (commands.thrust, commands.rudder, commands.stern_plane)
        if not all(math.isfinite(value) for value in command_values):
            raise ValueError(f'commands must be finite, got {commands}')
        n_steps = self.steps_in(duration)
        self._state = None
        self._advance(commands, n_steps)
        self._steps += n_steps
        return self.state

    def measure(self) -> VehicleState:
        """State as measured now (true state plus seeded sensor noise)."""
        if not self._noise.active:
            return self.state
        return VehicleState.from_array(self._noise.apply(self._x))

    @abstractmethod
    def _advance(self, commands: Commands, n_steps: int) -> None:
        """Integrate ``self._x`` in place over ``n_steps`` steps with ``commands`` held."""

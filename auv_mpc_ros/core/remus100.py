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
The nonlinear 6-DOF REMUS 100 as a plant: a constant ocean current, actuators, sensor noise.

:class:`Remus100Plant` integrates the equations of motion of
:mod:`auv_mpc_ros.core.remus100_dynamics` (compiled RK4) with the parameters of
:mod:`auv_mpc_ros.core.remus100_parameters` (a vehicle file) and the actuator
dynamics of :mod:`auv_mpc_ros.core.actuators`.  The parameters, their table and
the linearisation (:mod:`auv_mpc_ros.core.linearisation`) are importable from
here too, where the rest of the package has always found them.
"""

from dataclasses import astuple, dataclass
import math
from typing import Optional

import numpy as np

from .actuators import ActuatorLimits
from .linearisation import comparison_table, linearise
from .plant_base import FixedStepPlant, PlantDivergedError, SensorNoise
from .remus100_dynamics import (
    derivative, integrate, MAX_PITCH, N_STATES, RPM, surge_through_water, THRUST)
from .remus100_parameters import (
    EQUATION_FIELDS, parameter_table, Remus100Parameters, SWITCH_CHOICES)
from .vehicle import Commands, VehicleState

__all__ = ['comparison_table', 'EQUATION_FIELDS', 'linearise', 'MAX_PITCH', 'OceanCurrent',
           'parameter_table', 'Remus100Parameters', 'Remus100Plant', 'SWITCH_CHOICES']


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
        self._integrated = np.zeros(N_STATES + 1)
        # Load the compiled integrator now (zero steps on a scratch state): numba's one-off
        # cache load (~0.2 s a process) then never lands in the first step of a timed run.
        integrate(self._integrated.copy(), self._commands, self._coefficients,
                  self._mass_inverse, self._limit_values, self._propeller, self._current_ned,
                  self.dt, 0)

    def reset(self, initial: VehicleState) -> None:
        """Restart at ``initial``; with rpm propulsion the shaft turns to give its thrust."""
        super().reset(initial)
        self._integrated[RPM] = self._rpm_of(self._x)

    def _rpm_of(self, x: np.ndarray) -> float:
        if self.parameters.propulsion != 'rpm':
            return 0.0
        speed = surge_through_water(x, self._current_ned)
        return self.parameters.propeller_rpm(x[THRUST], speed)

    def trim_thrust(self, speed: float) -> float:
        """Return the thrust (N) that holds surge ``speed`` (m/s) in still water."""
        return self.parameters.trim_thrust(speed)

    def derivative(self, state: VehicleState, commands: Commands) -> np.ndarray:
        """Return d(state)/dt (array in STATE_FIELDS order) for ``commands``."""
        x = np.append(state.to_array(), 0.0)
        x[RPM] = self._rpm_of(x)
        out = np.empty(N_STATES + 1)
        derivative(x, _command_array(commands), self._coefficients, self._mass_inverse,
                   self._limit_values, self._propeller, self._current_ned, out)
        return out[:N_STATES]

    def _advance(self, commands: Commands, n_steps: int) -> None:
        self._commands[0] = commands.thrust
        self._commands[1] = commands.rudder
        self._commands[2] = commands.stern_plane
        integrated = self._integrated
        integrated[:N_STATES] = self._x
        done = integrate(integrated, self._commands, self._coefficients, self._mass_inverse,
                         self._limit_values, self._propeller, self._current_ned, self.dt,
                         n_steps)
        self._x[:] = integrated[:N_STATES]
        if done < n_steps:
            self._steps += done
            raise PlantDivergedError(
                f'remus100 left the valid state region at t = {self.time:.2f} s '
                f'(non-finite state or |pitch| > 89 deg): {self.state}')


def _command_array(commands: Commands) -> np.ndarray:
    return np.array([commands.thrust, commands.rudder, commands.stern_plane])

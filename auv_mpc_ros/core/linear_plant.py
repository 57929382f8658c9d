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
The paper's plant: its three decoupled linear models integrated exactly.

Speed ``M u' + R u = (1 - t_p) T`` (an absolute-speed model: u is the surge
speed itself, not an increment), steering ``[v, r, psi]`` driven by the rudder
and depth ``[w, q, z, theta]`` driven by the stern plane, all from
:mod:`auv_mpc_ros.core.models`.  The joint 8-state system is discretised once by
zero-order hold at the integration step, so under piecewise-constant commands
the model states are exact (to rounding).  North and east follow from the
kinematics ``n' = u cos(psi) - v sin(psi)``, ``e' = u sin(psi) + v cos(psi)``
by the trapezoidal rule (second order, the only approximation).  Roll and roll
rate stay zero.  The paper assumes instantaneous actuators, so the actuator
fields are the commands applied, clipped to the fin and thrust limits when
``limits`` is given.
"""

from typing import Optional

import numpy as np

from .actuators import ActuatorLimits
from .kernels import kernel
from .models import depth_model, LinearModel, speed_model, steering_model, zoh
from .plant_base import FixedStepPlant, SensorNoise
from .vehicle import Commands, STATE_FIELDS

#: Vehicle-state field of each linear-model state name.
MODEL_STATE_FIELDS = {
    'u': 'u', 'v': 'v', 'r': 'r', 'psi': 'yaw',
    'w': 'w', 'q': 'q', 'z': 'down', 'theta': 'pitch',
}

_NORTH = STATE_FIELDS.index('north')
_EAST = STATE_FIELDS.index('east')
_YAW = STATE_FIELDS.index('yaw')
_U = STATE_FIELDS.index('u')
_V = STATE_FIELDS.index('v')
_RUDDER = STATE_FIELDS.index('rudder')
_STERN_PLANE = STATE_FIELDS.index('stern_plane')
_THRUST = STATE_FIELDS.index('thrust')


@kernel
def integrate_linear(x, index, ad, bd, commands, dt, n_steps):
    """
    Advance the full state array ``x`` in place by ``n_steps`` ZOH steps of ``dt`` seconds.

    ``index[i]`` is the position in ``x`` of discrete-model state ``i``;
    ``ad``, ``bd`` the ZOH matrices at ``dt``; ``commands`` [thrust, rudder,
    stern_plane] held over all steps.
    """
    n = index.shape[0]
    z = np.empty(n)
    z_next = np.empty(n)
    drive = np.empty(n)
    for i in range(n):
        z[i] = x[index[i]]
        drive[i] = bd[i, 0] * commands[0] + bd[i, 1] * commands[1] + bd[i, 2] * commands[2]
    cos_yaw = np.cos(x[_YAW])
    sin_yaw = np.sin(x[_YAW])
    north_rate = x[_U] * cos_yaw - x[_V] * sin_yaw
    east_rate = x[_U] * sin_yaw + x[_V] * cos_yaw
    for _ in range(n_steps):
        for i in range(n):
            total = drive[i]
            for j in range(n):
                total += ad[i, j] * z[j]
            z_next[i] = total
        for i in range(n):
            z[i] = z_next[i]
            x[index[i]] = z_next[i]
        cos_yaw = np.cos(x[_YAW])
        sin_yaw = np.sin(x[_YAW])
        next_north_rate = x[_U] * cos_yaw - x[_V] * sin_yaw
        next_east_rate = x[_U] * sin_yaw + x[_V] * cos_yaw
        x[_NORTH] += 0.5 * dt * (north_rate + next_north_rate)
        x[_EAST] += 0.5 * dt * (east_rate + next_east_rate)
        north_rate = next_north_rate
        east_rate = next_east_rate
    x[_THRUST] = commands[0]
    x[_RUDDER] = commands[1]
    x[_STERN_PLANE] = commands[2]


class LinearPlant(FixedStepPlant):
    """
    The paper's decoupled linear models as one plant (exact ZOH at ``dt``).

    :param dt: integration step (s); the discrete matrices are computed once for it.
    :param speed: surge model with states [position, u] and input thrust (N);
        default :func:`speed_model` with its default (params-file) values.
    :param steering: model on [v, r, psi] with input rudder (rad); default the paper's.
    :param depth: model on [w, q, z, theta] with input stern plane (rad); default the paper's.
    :param limits: if given, commands are clipped to its fin and thrust limits
        (saturation only, no lag); ``None`` applies the commands unchanged.
    :param noise: sensor noise for :meth:`measure`; default none.
    """

    def __init__(self, dt: float = 0.01, speed: Optional[LinearModel] = None,
                 steering: Optional[LinearModel] = None, depth: Optional[LinearModel] = None,
                 limits: Optional[ActuatorLimits] = None, noise: Optional[SensorNoise] = None):
        super().__init__(dt, noise if noise is not None else SensorNoise())
        speed = (speed if speed is not None else speed_model()).select(['u'])
        models = (speed,
                  steering if steering is not None else steering_model(),
                  depth if depth is not None else depth_model())
        inputs = ('thrust', 'rudder', 'stern_plane')
        for model, input_name in zip(models, inputs):
            if model.is_discrete or model.input_name != input_name:
                raise ValueError(
                    f'{model.description or model.state_names}: need a continuous-time model '
                    f'with input {input_name!r}, got input {model.input_name!r}')
        names = [name for model in models for name in model.state_names]
        unknown = sorted(set(names) - set(MODEL_STATE_FIELDS))
        if unknown or len(set(names)) != len(names):
            raise ValueError(
                f'model states must be distinct names from {sorted(MODEL_STATE_FIELDS)}, '
                f'got {names}')
        n = len(names)
        a = np.zeros((n, n))
        b = np.zeros((n, len(inputs)))
        row = 0
        for column, model in enumerate(models):
            rows = slice(row, row + model.n_states)
            a[rows, rows] = model.A
            b[rows, column] = model.B[:, 0]
            row += model.n_states
        self.A = a
        self.B = b
        self.Ad, self.Bd = zoh(a, b, self.dt)
        self._index = np.array([STATE_FIELDS.index(MODEL_STATE_FIELDS[name]) for name in names],
                               dtype=np.int64)
        self._speed = speed
        self._limits = limits
        self._commands = np.zeros(len(inputs))
        # Load the compiled integrator now (zero steps on a scratch state), not in the
        # first step of a timed run.
        integrate_linear(self._x.copy(), self._index, self.Ad, self.Bd, self._commands, self.dt,
                         0)

    def trim_thrust(self, speed: float) -> float:
        """Return the thrust (N) that holds surge ``speed`` (m/s) steady on the speed model."""
        return float(-self._speed.A[0, 0] * speed / self._speed.B[0, 0])

    def _advance(self, commands: Commands, n_steps: int) -> None:
        if self._limits is not None:
            commands = self._limits.saturate(commands)
        self._commands[0] = commands.thrust
        self._commands[1] = commands.rudder
        self._commands[2] = commands.stern_plane
        integrate_linear(self._x, self._index, self.Ad, self.Bd, self._commands, self.dt,
                         n_steps)

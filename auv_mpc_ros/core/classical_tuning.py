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
Tuning rules of the classical autopilot (:mod:`auv_mpc_ros.core.classical`).

Pole placement on the axis' own linear model (Fossen 2011, ch. 12):

* speed, u' = -a u + b T: PI with the closed loop s^2 + 2 zeta w s + w^2:
  K_p = (2 zeta w - a) / b, K_i = w^2 / b;
* heading and pitch: the rate r (or q) of the [sway, rate] (or [heave, rate])
  sub-model reduced to the first-order Nomoto model r / delta = K / (1 + T s)
  (T = T1 + T2 - T3 of its poles and zero), plus for pitch the restoring
  moment kappa = -A[q, theta]; y'' = -y'/T - kappa y + (K/T) delta with
  delta = -(K_p e + K_d y' + K_i int e) gives s^2 + 2 zeta w s + w^2 for
  K_p = (w^2 - kappa) T / K, K_d = (2 zeta w - 1/T) T / K, and
  K_i = integral_ratio w K_p (the w/10 rule);
* depth, z' ~ -U theta: outer PI theta_c = -(K_pz (r - z) + K_iz int (r - z))
  with K_pz = w_z / U, w_z = outer_ratio w (time-scale separation),
  K_iz = integral_ratio w_z K_pz, theta_c limited to +- pitch_max.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from .control_law import StateLimit
from .models import LinearModel


@dataclass(frozen=True)
class ClassicalSettings:
    """
    Tuning-rule inputs of a classical axis law (``classical.*`` of its params section).

    :param sample_time: control period Ts (s).
    :param bandwidth: closed-loop natural frequency w of the (inner) loop (rad/s).
    :param damping: closed-loop damping ratio zeta.
    :param anti_windup: conditional integration on (True) or off.
    :param integral_ratio: PID laws only: K_i = integral_ratio * w * K_p.
    :param outer_ratio: depth only: outer-loop bandwidth over the pitch-loop bandwidth.
    :param reference_bandwidth: heading only: reference-model natural frequency (rad/s).
    :param turn_rate_max: heading only: largest reference turn rate (rad/s).
    """

    sample_time: float
    bandwidth: float
    damping: float
    anti_windup: bool
    integral_ratio: Optional[float] = None
    outer_ratio: Optional[float] = None
    reference_bandwidth: Optional[float] = None
    turn_rate_max: Optional[float] = None

    def __post_init__(self):
        for name in ('sample_time', 'bandwidth', 'damping', 'outer_ratio',
                     'reference_bandwidth', 'turn_rate_max'):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float))
                                          and math.isfinite(value) and value > 0.0):
                raise ValueError(f'classical {name} must be a positive number, got {value!r}')
        if self.integral_ratio is not None and not (
                isinstance(self.integral_ratio, (int, float))
                and math.isfinite(self.integral_ratio) and self.integral_ratio >= 0.0):
            raise ValueError(f'classical integral_ratio must be >= 0, got '
                             f'{self.integral_ratio!r}')
        if not isinstance(self.anti_windup, bool):
            raise ValueError(f'classical anti_windup must be true or false, got '
                             f'{self.anti_windup!r}')

    def require(self, *names: str) -> None:
        """Raise ValueError unless the axis-specific settings ``names`` are given."""
        missing = [f'classical.{name}' for name in names if getattr(self, name) is None]
        if missing:
            raise ValueError(f'missing parameter(s): {", ".join(missing)}')


@dataclass(frozen=True)
class PidGains:
    """Gains of u = -(kp e + kd y' + ki int e) (input unit per output unit, per s, times s)."""

    kp: float
    ki: float
    kd: float = 0.0


def input_column(model: LinearModel) -> np.ndarray:
    """Effect of the actuator position on x_m' (B, or the actuator-lag state's column of A)."""
    if model.input_name in model.state_names:
        return model.A[:, model.state_index(model.input_name)]
    return model.B[:, 0]


def nomoto(model: LinearModel, velocity: str, rate: str) -> Tuple[float, float]:
    """
    First-order Nomoto model r / delta = K / (1 + T s) of the [velocity, rate] sub-model.

    ``K`` is the static gain and T = T1 + T2 - T3 (s) from the poles
    -1/T1, -1/T2 and the zero -1/T3 (T may be negative: directionally unstable).
    """
    index = [model.state_index(velocity), model.state_index(rate)]
    A = model.A[np.ix_(index, index)]
    b = input_column(model)[index]
    # rate / delta = (b_r s + a_rv b_v - a_vv b_r) / (s^2 - tr(A) s + det(A))
    zero_gain = b[1]
    static = A[1, 0] * b[0] - A[0, 0] * b[1]
    det = float(np.linalg.det(A))
    if abs(det) < 1e-12 or abs(static) < 1e-12:
        raise ValueError(f'{model.description}: no Nomoto model of {rate} (singular)')
    gain = static / det
    poles = np.linalg.eigvals(A)
    time_constant = float(np.sum(-1.0 / poles).real) - (zero_gain / static)
    return float(gain), time_constant


def second_order_pid(gain: float, time_constant: float, restoring: float,
                     settings: ClassicalSettings) -> PidGains:
    """Place y'' = -y'/T - kappa y + (K/T) delta under PID at (bandwidth, damping)."""
    settings.require('integral_ratio')
    w, zeta = settings.bandwidth, settings.damping
    if not w * w > restoring:
        raise ValueError(f'classical bandwidth {w} rad/s must exceed the restoring frequency '
                         f'{math.sqrt(max(restoring, 0.0)):.3g} rad/s')
    beta = gain / time_constant
    kp = (w * w - restoring) / beta
    kd = (2.0 * zeta * w - 1.0 / time_constant) / beta
    return PidGains(kp=kp, ki=settings.integral_ratio * w * kp, kd=kd)


def pitch_limit(state_limits: Sequence[StateLimit]) -> float:
    """Return the pitch bound of the depth axis' state limits (rad); ValueError if none."""
    for limit in state_limits:
        if limit.state == 'theta':
            return min(limit.upper, -limit.lower)
    raise ValueError('the classical depth law needs limits.pitch_max')

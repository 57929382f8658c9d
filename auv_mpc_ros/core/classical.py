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
A classical autopilot: speed PI, heading PID with a reference model, cascaded depth PID.

Each law has the interface of :class:`~auv_mpc_ros.core.controller.Controller`
(``step``, ``reset``, ``take_memory``, ``previous_input``, ``model``,
``settings.sample_time``), so :class:`~auv_mpc_ros.core.autopilot.AxisController`
wires it to the vehicle, filters its state and schedules it on speed exactly
as it does the MPC.  Every command obeys the same magnitude and per-period rate
limits; the error is e = y - r (heading wrapped into (-pi, pi]).  The gains come
from the pole-placement rules of :mod:`auv_mpc_ros.core.classical_tuning`.

Anti-windup (``anti_windup``) is conditional integration: an integrator stops
while its loop's output is at a limit and its error pushes further into it.
Without it, the depth integrator winds up during a long pitch-limited dive
and the vehicle overshoots far past the target.
"""

from dataclasses import dataclass
import math
import time
from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np

from .classical_tuning import (
    ClassicalSettings, input_column, nomoto, PidGains, pitch_limit, second_order_pid)
from .config import require_params
from .control_law import InputLimits, StateLimit, StepResult, StepStatus
from .frames import wrap_angle
from .models import LinearModel


class _Pid:
    """u = -(kp e + kd y' + I) with I' = ki e, conditional integration at the limits."""

    def __init__(self, gains: PidGains, period: float, anti_windup: bool):
        self.gains = gains
        self.period = period
        self.anti_windup = anti_windup
        self.integral = 0.0

    def output(self, error: float, rate: float, low: float, high: float) -> Tuple[float, bool]:
        """Return (command within [low, high], whether it was clipped); advance I."""
        gains = self.gains
        proportional = gains.kp * error + gains.kd * rate
        integral = self.integral + gains.ki * self.period * error
        raw = -(proportional + integral)
        if self.anti_windup and ((raw > high and integral < self.integral)
                                 or (raw < low and integral > self.integral)):
            integral = self.integral
            raw = -(proportional + integral)
        self.integral = integral
        value = min(max(raw, low), high)
        return value, value != raw


@dataclass(frozen=True)
class _Settings:
    sample_time: float


class ClassicalLaw:
    """
    Common part of the axis laws: limits, memory and the Controller interface.

    Subclasses implement :meth:`_command` (state, set point, command window) and
    :meth:`_restart` (memory after a reset, from the applied input).
    """

    #: The law's output is an angle (errors wrapped into (-pi, pi]).
    wrap_output = False

    def __init__(self, model: LinearModel, settings: ClassicalSettings, limits: InputLimits,
                 state_limits: Sequence[StateLimit] = (), speed: float = 1.0):
        """
        Tune for ``model`` (continuous-time, model units) under ``limits``.

        :param state_limits: the axis' state limits (the depth law limits its pitch
            command to the pitch bound).
        :param speed: surge speed U (m/s) of the model's operating point.
        """
        if model.is_discrete:
            raise ValueError('the classical laws are tuned on the continuous-time model')
        self.model = model
        self.tuning = settings
        self.settings = _Settings(settings.sample_time)
        self.limits = limits
        self.output_index = int(np.flatnonzero(model.C[0])[0])
        self._previous_input: Optional[float] = None
        self._started = False

    @property
    def previous_input(self) -> Optional[float]:
        """Return the input applied over the last period (None right after a reset)."""
        return self._previous_input

    def reset(self, previous_input: Optional[float] = None) -> None:
        """Forget the memory; the next step starts from ``previous_input`` or the actuator."""
        self._previous_input = previous_input
        self._started = False

    def take_memory(self, other: 'ClassicalLaw', previous_input: Optional[float] = None) -> None:
        """
        Continue from ``other``'s integrators, reference and input (speed schedule).

        :param previous_input: the input to continue from instead of ``other``'s
            (input unit), as the MPC's ``take_memory`` takes it.
        """
        self._previous_input = other._previous_input if previous_input is None \
            else previous_input
        self._started = other._started
        self._copy_memory(other)

    def error(self, state: np.ndarray, setpoint: float) -> float:
        """Return e = y - r (wrapped for an angle)."""
        error = state[self.output_index] - setpoint
        return float(wrap_angle(error)) if self.wrap_output else float(error)

    def step(self, state: Sequence[float], setpoint: float,
             applied_input: Optional[float] = None) -> StepResult:
        """Compute the command for the coming period; never raises on bad numbers."""
        start = time.perf_counter()
        limits = self.limits
        if self._previous_input is None:
            self._previous_input = limits.start_input(applied_input)
        u_prev = self._previous_input
        state = np.array(state, dtype=float)
        if state.shape != (self.model.n_states,) or not np.all(np.isfinite(state)) \
                or not math.isfinite(setpoint):
            return StepResult(u_prev, StepStatus.FALLBACK, solve_time=time.perf_counter() - start,
                              message='non-finite state or set point: input held')
        if not self._started:
            self._restart(state, u_prev)
            self._started = True
        low = max(limits.lower, u_prev - limits.rate)
        high = min(limits.upper, u_prev + limits.rate)
        u, clipped = self._command(state, setpoint, low, high)
        self._previous_input = u
        status = StepStatus.CONSTRAINED if clipped else StepStatus.UNCONSTRAINED
        return StepResult(u, status, int(clipped), time.perf_counter() - start)

    def _restart(self, state: np.ndarray, applied: float) -> None:
        raise NotImplementedError

    def _copy_memory(self, other: 'ClassicalLaw') -> None:
        raise NotImplementedError

    def _command(self, state: np.ndarray, setpoint: float, low: float,
                 high: float) -> Tuple[float, bool]:
        raise NotImplementedError


class SpeedPi(ClassicalLaw):
    """Surge speed PI on u' = -a u + b thrust."""

    def __init__(self, model: LinearModel, settings: ClassicalSettings, limits: InputLimits,
                 state_limits: Sequence[StateLimit] = (), speed: float = 1.0):
        """Tune by pole placement on the first-order speed model."""
        super().__init__(model, settings, limits, state_limits, speed)
        index = model.state_index('u')
        a, b = -float(model.A[index, index]), float(input_column(model)[index])
        w, zeta = settings.bandwidth, settings.damping
        self.gains = PidGains(kp=(2.0 * zeta * w - a) / b, ki=w * w / b)
        self._pid = _Pid(self.gains, settings.sample_time, settings.anti_windup)

    def _restart(self, state, applied):
        self._pid.integral = -applied

    def _copy_memory(self, other):
        self._pid.integral = other._pid.integral

    def _command(self, state, setpoint, low, high):
        return self._pid.output(self.error(state, setpoint), 0.0, low, high)


class HeadingPid(ClassicalLaw):
    """Heading PID on the Nomoto model, following a second-order reference model."""

    wrap_output = True

    def __init__(self, model: LinearModel, settings: ClassicalSettings, limits: InputLimits,
                 state_limits: Sequence[StateLimit] = (), speed: float = 1.0):
        """Tune by pole placement on the Nomoto model of the [v, r] sub-model."""
        super().__init__(model, settings, limits, state_limits, speed)
        settings.require('reference_bandwidth', 'turn_rate_max')
        gain, time_constant = nomoto(model, 'v', 'r')
        self.gains = second_order_pid(gain, time_constant, 0.0, settings)
        self._pid = _Pid(self.gains, settings.sample_time, settings.anti_windup)
        self._rate_index = model.state_index('r')
        self.reference = np.zeros(2)  # heading (rad) and turn rate (rad/s) of the reference

    def _restart(self, state, applied):
        self._pid.integral = -applied
        self.reference[:] = (state[self.output_index], state[self._rate_index])

    def _copy_memory(self, other):
        self._pid.integral = other._pid.integral
        self.reference[:] = other.reference

    def _advance_reference(self, setpoint: float) -> None:
        """One period of psi_d'' = w_r^2 (r - psi_d) - 2 w_r r_d with |r_d| <= turn_rate_max."""
        tuning, period = self.tuning, self.settings.sample_time
        heading, rate = self.reference
        w = tuning.reference_bandwidth
        acceleration = w * w * float(wrap_angle(setpoint - heading)) - 2.0 * w * rate
        rate = min(max(rate + period * acceleration, -tuning.turn_rate_max),
                   tuning.turn_rate_max)
        self.reference[:] = (float(wrap_angle(heading + period * rate)), rate)

    def _command(self, state, setpoint, low, high):
        self._advance_reference(setpoint)
        heading, rate = self.reference
        error = self.error(state, heading)
        return self._pid.output(error, state[self._rate_index] - rate, low, high)


class DepthCascade(ClassicalLaw):
    """Depth PI -> limited pitch command -> pitch PID -> stern plane."""

    def __init__(self, model: LinearModel, settings: ClassicalSettings, limits: InputLimits,
                 state_limits: Sequence[StateLimit] = (), speed: float = 1.0):
        """
        Tune both loops by pole placement on the depth model.

        :param state_limits: must bound theta: the pitch-command limit (rad).
        :param speed: surge speed U (m/s) of the model, for z' ~ -U theta.
        """
        super().__init__(model, settings, limits, state_limits, speed)
        settings.require('outer_ratio')
        pitch_max = pitch_limit(state_limits)
        if not (pitch_max > 0.0 and speed > 0.0):
            raise ValueError(f'depth cascade needs pitch_max > 0 and speed > 0, got '
                             f'{pitch_max}, {speed}')
        self.pitch_max = pitch_max
        self._pitch, self._pitch_rate = model.state_index('theta'), model.state_index('q')
        gain, time_constant = nomoto(model, 'w', 'q')
        restoring = -float(model.A[self._pitch_rate, self._pitch])
        self.pitch_gains = second_order_pid(gain, time_constant, restoring, settings)
        outer = settings.outer_ratio * settings.bandwidth
        # theta_c = -(K_pz (r - z) + I_z) with z' ~ -U theta: a vehicle above r pitches down.
        self.depth_gains = PidGains(kp=outer / speed,
                                    ki=settings.integral_ratio * outer * outer / speed)
        self._depth_pid = _Pid(self.depth_gains, settings.sample_time, settings.anti_windup)
        self._pitch_pid = _Pid(self.pitch_gains, settings.sample_time, settings.anti_windup)
        self.pitch_command = 0.0

    def _restart(self, state, applied):
        self._depth_pid.integral = 0.0
        self._pitch_pid.integral = -applied

    def _copy_memory(self, other):
        self._depth_pid.integral = other._depth_pid.integral
        self._pitch_pid.integral = other._pitch_pid.integral

    def _command(self, state, setpoint, low, high):
        self.pitch_command, _ = self._depth_pid.output(
            -(state[self.output_index] - setpoint), 0.0, -self.pitch_max, self.pitch_max)
        error = state[self._pitch] - self.pitch_command
        return self._pitch_pid.output(error, state[self._pitch_rate], low, high)


#: The classical law of each axis.
_LAWS = {'speed': SpeedPi, 'steering': HeadingPid, 'depth': DepthCascade}

#: ClassicalSettings field of each ``classical.*`` parameter that every axis needs.
_REQUIRED = ('bandwidth', 'damping', 'anti_windup')
_OPTIONAL = ('integral_ratio', 'outer_ratio', 'reference_bandwidth', 'turn_rate_max')


def classical_law(axis: str, params: Mapping[str, Any], model: LinearModel,
                  settings: Any, limits: InputLimits, state_limits: Sequence[StateLimit],
                  speed: float) -> ClassicalLaw:
    """
    Build the classical law of ``axis`` from its flat params (``classical.*``).

    :param settings: the axis' MPC settings (only ``sample_time`` is used).
    :param state_limits: the axis' state limits (depth: the pitch bound limits theta_c).
    :param speed: surge speed (m/s) of ``model``'s operating point.
    ValueError names the offending parameter(s).
    """
    require_params(params, [f'classical.{name}' for name in _REQUIRED])
    try:
        tuning = ClassicalSettings(
            sample_time=settings.sample_time,
            **{name: params[f'classical.{name}'] for name in _REQUIRED},
            **{name: params[f'classical.{name}'] for name in _OPTIONAL
               if f'classical.{name}' in params})
        return _LAWS[axis](model, tuning, limits, state_limits, speed)
    except (ValueError, TypeError) as error:
        raise ValueError(f'{axis}_controller classical.* parameters: {error}') from None

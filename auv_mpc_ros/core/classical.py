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
limits; the error is e = y - r (heading wrapped into (-pi, pi]).

Tuning rule (pole placement on the axis' own linear model, Fossen 2011, ch. 12):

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

from .control_law import InputLimits, StateLimit, StepResult, StepStatus
from .frames import wrap_angle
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


def pitch_limit(state_limits: Sequence[StateLimit]) -> float:
    """Return the pitch bound of the depth axis' state limits (rad); ValueError if none."""
    for limit in state_limits:
        if limit.state == 'theta':
            return min(limit.upper, -limit.lower)
    raise ValueError('the classical depth law needs limits.pitch_max')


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
    missing = [f'classical.{name}' for name in _REQUIRED if f'classical.{name}' not in params]
    if missing:
        raise ValueError(f'missing parameter(s): {", ".join(missing)}')
    try:
        tuning = ClassicalSettings(
            sample_time=settings.sample_time,
            **{name: params[f'classical.{name}'] for name in _REQUIRED},
            **{name: params[f'classical.{name}'] for name in _OPTIONAL
               if f'classical.{name}' in params})
        return _LAWS[axis](model, tuning, limits, state_limits, speed)
    except (ValueError, TypeError) as error:
        raise ValueError(f'{axis}_controller classical.* parameters: {error}') from None

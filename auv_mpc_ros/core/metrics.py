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
Closed-loop performance metrics per axis (speed, steering, depth).

Definitions (``t_s`` the time of the axis' last set-point step, ``y0`` the
output at ``t_s``, ``r`` the final set point, ``D = r - y0``):

* rise time: from the first crossing of y0 + 0.1 D to the first crossing of
  y0 + 0.9 D (s, linear interpolation between samples);
* settling time: from ``t_s`` until the output enters the band |y - r| <=
  2 % |D| for good (s; None if it is outside at the end of the run);
* overshoot: the largest excursion beyond r in the direction of the step
  (output units, >= 0; also in % of |D|);
* steady-state error: r minus the mean output over the last 10 % of the
  step segment;
* IAE: integral of |r - y| over the whole run (trapezoid rule; heading
  errors wrapped into (-pi, pi]), plus RMS and max |error|;
* control effort: total variation sum |u[k] - u[k-1]| of the commanded
  input (input units); peak input: max |u|;
* reversals: sign changes of the command's motion (Delta u = u[k] - u[k-1])
  whose swing back from the last extreme exceeds :data:`REVERSAL_DEAD_BAND` of
  the input range (servo reversals wear the actuator);
* hold excursion: the largest |error| once the output has reached its set
  point (within :data:`HOLD_BAND` of the step, or from the start) in each
  segment of constant set point: what a current or a disturbance costs
  while the axis is holding (e.g. the heading swing of a start in a current);
* constraint violations: control instants whose command leaves
  [input_min, input_max], whose change exceeds input_rate_max, or whose
  true limited state (pitch for depth) exceeds its bound, each beyond a
  tolerance of 1e-6.

Step metrics (rise, settling, overshoot, steady-state error) are None for an
axis without a step (held set point, or a sinusoid).
"""

from dataclasses import asdict, dataclass
import math
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from .autopilot import AXES, AXIS_SPECS, node_name, SETPOINT_FIELDS
from .control_law import StepStatus
from .frames import wrap_angle
from .scenarios import AxisSchedule, Scenario
from .simulation import Trajectory

#: Slack (input or state units) before a limit counts as violated.
VIOLATION_TOLERANCE = 1e-6

#: Fraction of the step segment averaged for the steady-state error.
STEADY_STATE_FRACTION = 0.1

#: Swings below this fraction of the input range (0.27 deg of fin, 0.11 N) are no reversals.
REVERSAL_DEAD_BAND = 0.01

#: Band within which the output has reached its set point, for the hold excursion:
#: this fraction of the step, or this many output units (m/s, rad, m) at least.
HOLD_BAND = 0.02


def _first_crossing(time: np.ndarray, progress: np.ndarray, level: float) -> Optional[float]:
    """First time (interpolated) at which ``progress`` reaches ``level``; None if never."""
    above = np.flatnonzero(progress >= level)
    if above.size == 0:
        return None
    i = above[0]
    if i == 0:
        return float(time[0])
    p0, p1 = progress[i - 1], progress[i]
    return float(time[i - 1] + (level - p0) / (p1 - p0) * (time[i] - time[i - 1]))


def rise_time(time: np.ndarray, output: np.ndarray, initial: float, final: float,
              low: float = 0.1, high: float = 0.9) -> Optional[float]:
    """
    Time (s) the output takes from ``low`` to ``high`` of the way from ``initial`` to ``final``.

    None if the output never reaches ``high`` (or ``initial == final``).
    """
    span = final - initial
    if span == 0.0:
        return None
    progress = (np.asarray(output, dtype=float) - initial) / span
    time = np.asarray(time, dtype=float)
    t_low = _first_crossing(time, progress, low)
    t_high = _first_crossing(time, progress, high)
    if t_low is None or t_high is None:
        return None
    return t_high - t_low


def settling_time(time: np.ndarray, error: np.ndarray, band: float) -> Optional[float]:
    """
    Time (s) after ``time[0]`` from which |error| stays <= ``band``.

    The exit from the band is interpolated between the last sample outside
    and the next one.  None if the last sample is outside the band.
    """
    time = np.asarray(time, dtype=float)
    magnitude = np.abs(np.asarray(error, dtype=float))
    outside = np.flatnonzero(magnitude > band)
    if outside.size == 0:
        return 0.0
    i = outside[-1]
    if i == magnitude.size - 1:
        return None
    e0, e1 = magnitude[i], magnitude[i + 1]
    crossing = time[i] + (e0 - band) / (e0 - e1) * (time[i + 1] - time[i])
    return float(crossing - time[0])


def overshoot(output: np.ndarray, initial: float, final: float) -> float:
    """Largest excursion (output units, >= 0) beyond ``final`` in the direction of the step."""
    direction = math.copysign(1.0, final - initial)
    return max(0.0, float(np.max((np.asarray(output, dtype=float) - final) * direction)))


def integral_absolute_error(time: np.ndarray, error: np.ndarray) -> float:
    """Integral of |error| over ``time`` (trapezoid rule; error units x s)."""
    return float(np.trapezoid(np.abs(np.asarray(error, dtype=float)),
                              np.asarray(time, dtype=float)))


def total_variation(signal: np.ndarray) -> float:
    """Control effort sum |u[k] - u[k-1]| (units of u)."""
    return float(np.sum(np.abs(np.diff(np.asarray(signal, dtype=float)))))


def reversals(command: np.ndarray, dead_band: float) -> int:
    """
    Count the reversals of ``command``: turning points with a swing above ``dead_band``.

    The command's direction of motion changes when it moves back from its last
    extreme by more than ``dead_band`` (input units); jitter within the band is no
    reversal (a servo's backlash hides it), however many samples it lasts.
    """
    values = np.asarray(command, dtype=float)
    if values.size == 0:
        return 0
    count, direction, extreme = 0, 0.0, float(values[0])
    for value in values[1:].tolist():
        if direction == 0.0:
            if abs(value - extreme) > dead_band:
                direction, extreme = math.copysign(1.0, value - extreme), value
        elif (value - extreme) * direction > 0.0:
            extreme = value
        elif (extreme - value) * direction > dead_band:
            count, direction, extreme = count + 1, -direction, value
    return count


def manoeuvre_reversals(time: np.ndarray, command: np.ndarray, setpoint: np.ndarray,
                        output: np.ndarray, dead_band: float) -> Tuple[int, int]:
    """
    Reversals of ``command`` in the two manoeuvres of a step: its start and its arrival.

    The start (a dive's pitch-over) runs from the first sample for 30 s, or until
    the arrival if sooner; the arrival (the level-off) from 5 s before the output
    first comes within 10 % of the step (2 output units at least) to 40 s after.

    :param time: sample times (s); the step is at time[0].
    :param command: the fin command (rad) per sample.
    :param setpoint: set point per sample (its last value is the target).
    :param output: controlled output per sample.
    :param dead_band: swing below which a turning point is no reversal (input units).
    :return: (reversals at the start, reversals at the arrival).
    """
    time, command = np.asarray(time, dtype=float), np.asarray(command, dtype=float)
    output = np.asarray(output, dtype=float)
    error = np.abs(np.asarray(setpoint, dtype=float) - output)
    step = abs(float(setpoint[-1]) - float(output[0]))
    near = np.flatnonzero(error < max(2.0, 0.1 * step))
    arrival = time[near[0]] if near.size else time[-1]
    start = command[time < min(time[0] + 30.0, arrival)]
    end = command[(time >= arrival - 5.0) & (time < arrival + 40.0)]
    return reversals(start, dead_band), reversals(end, dead_band)


def hold_excursion(setpoint: np.ndarray, error: np.ndarray, band: float) -> float:
    """
    Largest |error| once the output is within the band, per constant set-point segment.

    :param setpoint: set point per sample; a segment is a run of equal values.
    :param error: set point minus output per sample (wrapped for angles).
    :param band: absolute band (output units) for a segment that starts on target;
        a segment after a step of size D uses ``band`` or 2 % of |D|, the larger.
    """
    setpoint = np.asarray(setpoint, dtype=float)
    magnitude = np.abs(np.asarray(error, dtype=float))
    starts = np.concatenate([[0], np.flatnonzero(np.diff(setpoint) != 0.0) + 1, [setpoint.size]])
    worst = 0.0
    for begin, end in zip(starts[:-1], starts[1:]):
        step = abs(setpoint[begin] - setpoint[begin - 1]) if begin > 0 else 0.0
        inside = np.flatnonzero(magnitude[begin:end] <= max(band, HOLD_BAND * step))
        if inside.size:
            worst = max(worst, float(magnitude[begin + inside[0]:end].max()))
    return worst


@dataclass(frozen=True)
class AxisLimits:
    """
    Limits an axis is checked against.

    :param input_min: lowest command (N or rad).
    :param input_max: highest command (N or rad).
    :param input_rate_max: largest change of the command per control period.
    :param state_field: VehicleState field with a magnitude bound (``pitch`` for
        depth), or None.
    :param state_max: the bound on |state_field| (rad).
    """

    input_min: float
    input_max: float
    input_rate_max: float
    state_field: Optional[str] = None
    state_max: float = math.inf


#: Parameter of a controller node bounding a state, and the state it bounds.
_STATE_LIMIT_PARAMS = {'limits.pitch_max': 'pitch'}


def limits_from_params(params: Mapping[str, Any], node: str) -> AxisLimits:
    """
    Read the AxisLimits of the controller node ``node`` (e.g. ``depth_controller``).

    :param params: the output of :func:`auv_mpc_ros.core.config.load_params`.
    :param node: controller node name.
    """
    if node not in params:
        raise ValueError(f'no parameters for node {node!r}')
    section = params[node]
    try:
        values = [float(section[f'limits.{name}'])
                  for name in ('input_min', 'input_max', 'input_rate_max')]
    except KeyError as error:
        raise ValueError(f'{node}: missing parameter {error.args[0]}') from None
    state = [(field, float(section[name]))
             for name, field in _STATE_LIMIT_PARAMS.items() if name in section]
    if state:
        return AxisLimits(*values, state_field=state[0][0], state_max=state[0][1])
    return AxisLimits(*values)


@dataclass(frozen=True)
class AxisMetrics:
    """Metrics of one axis (see the module docstring for the definitions; SI units)."""

    axis: str
    step_time: Optional[float]
    step_size: Optional[float]
    rise_time: Optional[float]
    settling_time: Optional[float]
    overshoot: Optional[float]
    overshoot_percent: Optional[float]
    steady_state_error: Optional[float]
    iae: float
    rms_error: float
    max_abs_error: float
    control_effort: float
    peak_input: float
    input_violations: int
    rate_violations: int
    state_violations: int
    state_peak: Optional[float]
    reversals: int
    hold_excursion: Optional[float]

    def to_dict(self) -> Dict[str, Any]:
        """Plain JSON-serialisable dict (None for metrics that do not apply)."""
        return asdict(self)


def axis_metrics(axis: str, time: np.ndarray, output: np.ndarray, setpoint: np.ndarray,
                 command: np.ndarray, limits: AxisLimits,
                 step: Optional[Tuple[float, float]] = None, angular: bool = False,
                 limited_state: Optional[np.ndarray] = None) -> AxisMetrics:
    """
    Compute the metrics of one axis from sampled signals.

    :param axis: axis name (for the record).
    :param time: sample times (s), increasing.
    :param output: controlled output (m/s, rad or m) at ``time``.
    :param setpoint: set point at ``time``.
    :param command: command held from each sample (N or rad).
    :param limits: the axis' limits.
    :param step: (t_s, nominal step size) of the last set-point step, or None
        for an axis without a step.
    :param angular: wrap errors into (-pi, pi] (heading).
    :param limited_state: samples of ``limits.state_field``, if it has one.
    """
    time = np.asarray(time, dtype=float)
    output = np.asarray(output, dtype=float)
    setpoint = np.asarray(setpoint, dtype=float)
    command = np.asarray(command, dtype=float)
    error = setpoint - output
    if angular:
        error = wrap_angle(error)
        # Output seen from the set point, so that angles compare without 2 pi jumps.
        output = setpoint - error
    step_values = {'rise_time': None, 'settling_time': None, 'overshoot': None,
                   'overshoot_percent': None, 'steady_state_error': None}
    step_time = step_size = None
    if step is not None:
        step_time, step_size = float(step[0]), float(step[1])
        segment = time >= step_time - 1e-9
        t, y, r = time[segment], output[segment], setpoint[segment]
        target, start = float(r[-1]), float(y[0])
        span = target - start
        if span != 0.0:
            tail = max(1, int(math.ceil(STEADY_STATE_FRACTION * y.size)))
            over = overshoot(y, start, target)
            step_values = {
                'rise_time': rise_time(t, y, start, target),
                'settling_time': settling_time(t, r - y, 0.02 * abs(span)),
                'overshoot': over, 'overshoot_percent': 100.0 * over / abs(span),
                'steady_state_error': float(target - np.mean(y[-tail:]))}
    rate = np.abs(np.diff(command))
    state_violations, state_peak = 0, None
    if limits.state_field is not None and limited_state is not None:
        magnitude = np.abs(np.asarray(limited_state, dtype=float))
        state_peak = float(np.max(magnitude))
        state_violations = int(np.count_nonzero(
            magnitude > limits.state_max + VIOLATION_TOLERANCE))
    return AxisMetrics(
        axis=axis, step_time=step_time, step_size=step_size, **step_values,
        iae=integral_absolute_error(time, error),
        rms_error=float(np.sqrt(np.mean(error ** 2))),
        max_abs_error=float(np.max(np.abs(error))),
        control_effort=total_variation(command),
        peak_input=float(np.max(np.abs(command))),
        input_violations=int(np.count_nonzero(
            (command < limits.input_min - VIOLATION_TOLERANCE)
            | (command > limits.input_max + VIOLATION_TOLERANCE))),
        rate_violations=int(np.count_nonzero(
            rate > limits.input_rate_max + VIOLATION_TOLERANCE)),
        state_violations=state_violations, state_peak=state_peak,
        reversals=reversals(command,
                            REVERSAL_DEAD_BAND * (limits.input_max - limits.input_min)),
        hold_excursion=(hold_excursion(setpoint, error, HOLD_BAND)
                        if np.all(np.isfinite(setpoint)) else None))


#: Units of each axis' output and input, for tables.
AXIS_UNITS = {'speed': ('m/s', 'N'), 'steering': ('rad', 'rad'), 'depth': ('m', 'rad')}


def params_limits(params: Mapping[str, Any]) -> Dict[str, AxisLimits]:
    """Read the AxisLimits of every axis from :func:`~auv_mpc_ros.core.config.load_params`."""
    return {axis: limits_from_params(params, node_name(axis)) for axis in AXES}


def last_step(schedule: AxisSchedule, initial: float, duration: float,
              angular: bool = False) -> Optional[Tuple[float, float]]:
    """
    (time s, nominal size) of the last step of a piecewise-constant schedule before ``duration``.

    The size of a step at t = 0 is measured from ``initial`` (the initial
    output); None for a sinusoid or when the set point never moves.
    """
    if not schedule.is_step_sequence:
        return None
    times = [t for t in schedule.times if t < duration]
    values = schedule.values[:len(times)]
    before = values[-2] if len(values) > 1 else initial
    size = values[-1] - before
    if angular:
        size = float(wrap_angle(size))
    return (times[-1], size) if size != 0.0 else None


def trajectory_metrics(trajectory: Trajectory,
                       limits: Mapping[str, AxisLimits]) -> Dict[str, AxisMetrics]:
    """
    Metrics of every axis of ``trajectory`` (true outputs, logged commands).

    :param trajectory: a closed-loop run.
    :param limits: AxisLimits per axis (see :func:`params_limits`).
    """
    scenario = trajectory.scenario
    metrics = {}
    for axis in AXES:
        name = SETPOINT_FIELDS[axis]
        angular = AXIS_SPECS[axis].wrap_output
        axis_limits = limits[axis]
        step = last_step(scenario.schedule.axis(name), getattr(scenario.initial, name),
                         trajectory.duration, angular)
        limited = (trajectory.field(axis_limits.state_field)
                   if axis_limits.state_field is not None else None)
        metrics[axis] = axis_metrics(
            axis, trajectory.time, trajectory.output(axis), trajectory.setpoint(axis),
            trajectory.command(axis), axis_limits, step=step, angular=angular,
            limited_state=limited)
    return metrics


def _cell(value: Optional[float], digits: int = 3) -> str:
    return '-' if value is None else f'{value:.{digits}g}'


#: Table columns after the row label: header and how to render an AxisMetrics.
_TABLE_COLUMNS = (
    ('unit y [u]', lambda m: '{} [{}]'.format(*AXIS_UNITS[m.axis])),
    ('step', lambda m: _cell(m.step_size)),
    ('rise s', lambda m: _cell(m.rise_time)),
    ('settle 2% s', lambda m: _cell(m.settling_time, 4)),
    ('overshoot', lambda m: _cell(m.overshoot)),
    ('ss error', lambda m: _cell(m.steady_state_error)),
    ('IAE', lambda m: _cell(m.iae)),
    ('max |e|', lambda m: _cell(m.max_abs_error)),
    ('effort', lambda m: _cell(m.control_effort)),
    ('peak |u|', lambda m: _cell(m.peak_input)),
    ('violations u/du/x', lambda m: (f'{m.input_violations}/{m.rate_violations}/'
                                     f'{m.state_violations}')),
    ('peak |x|', lambda m: _cell(m.state_peak)),
    ('reversals', lambda m: str(m.reversals)),
    ('hold exc', lambda m: _cell(m.hold_excursion)),
)


def _table_rows(metrics: Mapping[str, AxisMetrics], label: str) -> list:
    rows = [[label] + [header for header, _ in _TABLE_COLUMNS]]
    return rows + [[key] + [render(m) for _, render in _TABLE_COLUMNS]
                   for key, m in metrics.items()]


def metrics_table(metrics: Mapping[str, AxisMetrics], label: str = 'axis') -> str:
    """
    Format per-axis metrics as a plain-text table.

    :param metrics: one row per entry, the key in the first column (headed ``label``).
    """
    rows = _table_rows(metrics, label)
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ['  '.join(cell.rjust(width) for cell, width in zip(row, widths)) for row in rows]
    lines.insert(1, '  '.join('-' * width for width in widths))
    return '\n'.join(lines)


def metrics_markdown(metrics: Mapping[str, AxisMetrics], label: str = 'axis') -> str:
    """Format the table of :func:`metrics_table` in Markdown."""
    rows = _table_rows(metrics, label)
    lines = ['| ' + ' | '.join(cell.replace('|', '\\|') for cell in row) + ' |' for row in rows]
    lines.insert(1, '|' + '---|' * len(rows[0]))
    return '\n'.join(lines)


def exercised_axes(scenario: Scenario) -> Tuple[str, ...]:
    """Return the axes whose set point moves in ``scenario`` (a step, or a sinusoid)."""
    moving = []
    for axis in AXES:
        name = SETPOINT_FIELDS[axis]
        schedule = scenario.schedule.axis(name)
        if not schedule.is_step_sequence or last_step(
                schedule, getattr(scenario.initial, name), scenario.duration) is not None:
            moving.append(axis)
    return tuple(moving)


def run_report(trajectory: Trajectory, metrics: Mapping[str, AxisMetrics]) -> Dict[str, Any]:
    """
    Summarise a run for JSON: scenario, plant, timing, controller status, metrics.

    ``controller`` counts per axis the control instants solved with active
    constraints, with the fallback law and with the set point reported
    unreachable (input pinned at a limit), and the largest solve time (s).
    """
    controller = {
        axis: {'constrained': int(np.count_nonzero(
                   trajectory.status[:, j] == StepStatus.CONSTRAINED.value)),
               'fallback': int(np.count_nonzero(
                   trajectory.status[:, j] == StepStatus.FALLBACK.value)),
               'unreachable': int(np.count_nonzero(trajectory.unreachable[:, j])),
               'max_solve_time': float(np.max(trajectory.solve_time[:, j]))}
        for j, axis in enumerate(AXES)}
    scenario = trajectory.scenario
    return {
        'scenario': scenario.name, 'description': scenario.description,
        'plant': trajectory.plant_name, 'duration': trajectory.duration,
        'control_period': trajectory.control_period, 'plant_dt': trajectory.plant_dt,
        'wall_time': trajectory.wall_time, 'real_time_factor': trajectory.real_time_factor,
        'exercised_axes': list(exercised_axes(scenario)),
        'controller': controller,
        'metrics': {axis: m.to_dict() for axis, m in metrics.items()},
    }

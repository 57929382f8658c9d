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
axis without a step (held set point, or a sinusoid).  The measures of one signal
are in :mod:`auv_mpc_ros.core.signal_metrics`.
"""

from dataclasses import asdict, dataclass
import math
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from .autopilot import AXES, AXIS_SPECS, node_name, SETPOINT_FIELDS
from .control_law import StepStatus
from .frames import wrap_angle
from .scenarios import AxisSchedule, Scenario
from .signal_metrics import HOLD_BAND, hold_excursion, integral_absolute_error, overshoot, \
    reversals, rise_time, settling_time, total_variation
from .simulation import Trajectory

#: Slack (input or state units) before a limit counts as violated.
VIOLATION_TOLERANCE = 1e-6

#: Fraction of the step segment averaged for the steady-state error.
STEADY_STATE_FRACTION = 0.1

#: Swings below this fraction of the input range (0.27 deg of fin, 0.11 N) are no reversals.
REVERSAL_DEAD_BAND = 0.01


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

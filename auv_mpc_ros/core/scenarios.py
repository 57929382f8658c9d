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
Set-point schedules and closed-loop scenarios, read from ``config/scenarios.yaml``.

A :class:`Schedule` gives the three set points (speed m/s, compass heading
rad, depth m) as functions of time: per axis a piecewise-constant step
sequence plus an optional sinusoid.  A :class:`Scenario` adds a duration and
the vehicle's initial speed, heading and depth.  ``config/scenarios.yaml`` is
the one source of the built-in scenarios (the paper's Figures 2-5 and a
survey leg); :func:`load_schedule_file` reads custom schedules from CSV or YAML
rows of ``time, speed, heading, depth``.
"""

from dataclasses import dataclass, fields
import math
import os
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np
import yaml

from .config import check_keys, default_params_file, read_csv_rows, read_number, \
    read_yaml
from .vehicle import Setpoints

SCENARIOS_FILE_NAME = 'scenarios.yaml'

#: Slack (s) with which a sample time counts as reaching a step time.
STEP_TIME_TOLERANCE = 1e-9

#: Set-point names in :class:`~auv_mpc_ros.core.vehicle.Setpoints` order.
SETPOINT_NAMES = tuple(f.name for f in fields(Setpoints))

#: State field each set point acts on (VehicleState names).
SETPOINT_STATE_FIELDS = {'speed': 'u', 'heading': 'yaw', 'depth': 'down'}

_SCENARIO_KEYS = {'figure', 'description', 'duration', 'initial', 'setpoints', 'plants'}
_OVERRIDE_KEYS = {'duration', 'initial', 'setpoints'}
_SINE_KEYS = {'amplitude', 'period', 'start'}
_AXIS_KEYS = {'steps', 'sine'}


@dataclass(frozen=True)
class Sine:
    """A sinusoid ``amplitude sin(2 pi (t - start) / period)`` for t >= start, 0 before."""

    amplitude: float
    period: float
    start: float = 0.0

    def __post_init__(self):
        if not (math.isfinite(self.amplitude) and math.isfinite(self.start)):
            raise ValueError(f'sine amplitude and start must be finite, got {self}')
        if not (math.isfinite(self.period) and self.period > 0.0):
            raise ValueError(f'sine period must be a positive number of seconds, got '
                             f'{self.period}')


@dataclass(frozen=True)
class AxisSchedule:
    """
    Set point of one axis as a function of time.

    ``times`` (s, strictly increasing, first 0) and ``values`` define a
    zero-order hold: values[i] applies on [times[i], times[i+1]).  An optional
    :class:`Sine` is added on top.
    """

    times: Tuple[float, ...]
    values: Tuple[float, ...]
    sine: Optional[Sine] = None

    def __post_init__(self):
        times = tuple(float(t) for t in self.times)
        values = tuple(float(v) for v in self.values)
        if not times or len(times) != len(values):
            raise ValueError(f'need as many step times as values (>= 1), got {len(times)} '
                             f'times and {len(values)} values')
        if times[0] != 0.0:
            raise ValueError(f'the first step must be at time 0, got {times[0]}')
        if not all(math.isfinite(x) for x in times + values):
            raise ValueError('step times and values must be finite')
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError(f'step times must be strictly increasing, got {times}')
        object.__setattr__(self, 'times', times)
        object.__setattr__(self, 'values', values)

    @classmethod
    def constant(cls, value: float) -> 'AxisSchedule':
        """Hold ``value`` for ever."""
        return cls((0.0,), (value,))

    @property
    def is_step_sequence(self) -> bool:
        """Tell whether the set point is piecewise constant (no sinusoid)."""
        return self.sine is None

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Set point at each of ``times`` (s), same shape."""
        times = np.asarray(times, dtype=float)
        # A step applies from its time even when k * Ts rounds a hair below it.
        index = np.searchsorted(self.times, times + STEP_TIME_TOLERANCE, side='right') - 1
        values = np.asarray(self.values)[np.clip(index, 0, None)]
        if self.sine is not None:
            phase = 2.0 * np.pi * (times - self.sine.start) / self.sine.period
            values = values + np.where(
                times >= self.sine.start, self.sine.amplitude * np.sin(phase), 0.0)
        return values

    def value(self, time: float) -> float:
        """Set point at ``time`` (s)."""
        return float(self.sample(np.array([time]))[0])


@dataclass(frozen=True)
class Schedule:
    """The three set points over time: speed (m/s), compass heading (rad), depth (m)."""

    speed: AxisSchedule
    heading: AxisSchedule
    depth: AxisSchedule

    def axis(self, name: str) -> AxisSchedule:
        """Schedule of the set point ``name`` (one of :data:`SETPOINT_NAMES`)."""
        if name not in SETPOINT_NAMES:
            raise ValueError(f'unknown set point {name!r}; expected one of {SETPOINT_NAMES}')
        return getattr(self, name)

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Set points at ``times`` (s) as an array (len(times), 3) in SETPOINT_NAMES order."""
        times = np.asarray(times, dtype=float)
        return np.column_stack([self.axis(name).sample(times) for name in SETPOINT_NAMES])

    def at(self, time: float) -> Setpoints:
        """Set points at ``time`` (s)."""
        return Setpoints(*self.sample(np.array([time]))[0].tolist())

    def last_change(self) -> float:
        """Time (s) of the last step on any axis (0 when all are constant)."""
        return max(self.axis(name).times[-1] for name in SETPOINT_NAMES)


@dataclass(frozen=True)
class Scenario:
    """
    A closed-loop run: schedule, duration (s) and initial condition.

    ``initial`` holds the vehicle's initial surge speed (m/s), compass heading
    (rad) and depth (m); the simulator starts the vehicle level and in trim there.
    """

    name: str
    duration: float
    initial: Setpoints
    schedule: Schedule
    description: str = ''
    figure: str = ''

    def __post_init__(self):
        if not (math.isfinite(self.duration) and self.duration > 0.0):
            raise ValueError(f'scenario {self.name!r}: duration must be a positive number of '
                             f'seconds, got {self.duration}')


def default_scenarios_file() -> Path:
    """Locate ``scenarios.yaml`` beside the params file (source tree first, then install)."""
    return default_params_file().with_name(SCENARIOS_FILE_NAME)


def _parse_steps(data: Any, what: str) -> Tuple[Tuple[float, ...], Tuple[float, ...]]:
    if not isinstance(data, (list, tuple)):
        value = read_number(data, what, finite=False)
        return (0.0,), (value,)
    pairs = []
    for item in data:
        if not isinstance(item, (list, tuple)) or len(item) != 2:
            raise ValueError(f'{what}: steps must be [time, value] pairs, got {item!r}')
        pairs.append((read_number(item[0], f'{what} step time', finite=False),
                      read_number(item[1], f'{what} value', finite=False)))
    if not pairs:
        raise ValueError(f'{what}: empty step list')
    return tuple(p[0] for p in pairs), tuple(p[1] for p in pairs)


def parse_axis_schedule(data: Any, what: str = 'set point') -> AxisSchedule:
    """
    Build an :class:`AxisSchedule` from its YAML form.

    :param data: a number (constant), a list of ``[time, value]`` pairs
        (steps), or a map ``{steps: <number or pairs>, sine: {amplitude,
        period, start}}``.
    :param what: name used in error messages.
    """
    if isinstance(data, Mapping):
        check_keys(data, _AXIS_KEYS, what)
        times, values = _parse_steps(data.get('steps', 0.0), what)
        sine = data.get('sine')
        if sine is not None:
            check_keys(sine, _SINE_KEYS, f'{what} sine')
            missing = {'amplitude', 'period'} - set(sine)
            if missing:
                raise ValueError(f'{what} sine: missing {sorted(missing)}')
            sine = Sine(**{key: read_number(value, f'{what} sine {key}', finite=False)
                           for key, value in sine.items()})
        return AxisSchedule(times, values, sine)
    times, values = _parse_steps(data, what)
    return AxisSchedule(times, values)


def _merge(base: Mapping, override: Optional[Mapping], what: str) -> Dict[str, Any]:
    if override is None:
        return dict(base)
    check_keys(override, set(SETPOINT_NAMES), what)
    return {**base, **override}


def scenario_from_dict(name: str, data: Mapping, plant: Optional[str] = None) -> Scenario:
    """
    Build the scenario ``name`` from its YAML map, with the overrides for ``plant`` applied.

    :param name: scenario name (for messages).
    :param data: map with ``duration``, ``initial``, ``setpoints`` and optional
        ``description``, ``figure`` and ``plants`` (per-plant overrides).
    :param plant: plant name whose overrides apply (None: the base scenario).
    """
    what = f'scenario {name!r}'
    check_keys(data, _SCENARIO_KEYS, what)
    plants = data.get('plants') or {}
    if not isinstance(plants, Mapping):
        raise ValueError(f'{what}: plants must be a map of plant name to overrides')
    override = plants.get(plant) or {}
    check_keys(override, _OVERRIDE_KEYS, f'{what} plants.{plant}')
    if 'duration' not in data:
        raise ValueError(f'{what}: missing duration')
    duration = read_number(override.get('duration', data['duration']), f'{what} duration',
                           finite=False)
    initial = data.get('initial') or {}
    check_keys(initial, set(SETPOINT_NAMES), f'{what} initial')
    initial = _merge(initial, override.get('initial'), f'{what} plants.{plant}.initial')
    missing = set(SETPOINT_NAMES) - set(initial)
    if missing:
        raise ValueError(f'{what}: initial needs {sorted(missing)}')
    initial = Setpoints(**{key: read_number(initial[key], f'{what} initial {key}', finite=False)
                           for key in SETPOINT_NAMES})
    setpoints = data.get('setpoints') or {}
    check_keys(setpoints, set(SETPOINT_NAMES), f'{what} setpoints')
    setpoints = _merge(setpoints, override.get('setpoints'), f'{what} plants.{plant}.setpoints')
    schedule = Schedule(**{
        key: (parse_axis_schedule(setpoints[key], f'{what} {key}') if key in setpoints
              else AxisSchedule.constant(getattr(initial, key)))
        for key in SETPOINT_NAMES})
    return Scenario(name=name, duration=duration, initial=initial, schedule=schedule,
                    description=str(data.get('description', '')),
                    figure=str(data.get('figure', '')))


def _read_yaml(path: os.PathLike) -> Any:
    with open(path) as stream:
        try:
            return read_yaml(stream)
        except yaml.YAMLError as error:
            raise ValueError(f'{path}: not valid YAML: {error}') from None


def load_scenario_table(path: Optional[os.PathLike] = None) -> Dict[str, Mapping]:
    """Read the raw scenario maps by name from ``scenarios.yaml`` (default location if None)."""
    path = Path(path) if path is not None else default_scenarios_file()
    table = _read_yaml(path)
    if not isinstance(table, Mapping) or not table:
        raise ValueError(f'{path}: expected a map of scenario names to scenarios')
    return dict(table)


def scenario_names(path: Optional[os.PathLike] = None) -> Tuple[str, ...]:
    """Return the names of the scenarios in ``scenarios.yaml``, in file order."""
    return tuple(load_scenario_table(path))


def load_scenario(name: str, plant: Optional[str] = None,
                  path: Optional[os.PathLike] = None) -> Scenario:
    """
    Load the scenario ``name`` from ``scenarios.yaml`` with ``plant``'s overrides applied.

    Raises ValueError listing the known names when ``name`` is not one of them.
    """
    table = load_scenario_table(path)
    if name not in table:
        raise ValueError(f'unknown scenario {name!r}; known: {", ".join(table)}')
    return scenario_from_dict(name, table[name], plant)


def _schedule_from_rows(rows: list, initial: Setpoints, path: os.PathLike) -> Schedule:
    """Build steps from rows of {time, speed?, heading?, depth?}; a missing value holds."""
    if not rows:
        raise ValueError(f'{path}: no schedule rows')
    current = {key: getattr(initial, key) for key in SETPOINT_NAMES}
    times = []
    columns = {key: [] for key in SETPOINT_NAMES}
    for number, row in enumerate(rows, start=1):
        check_keys(row, {'time', *SETPOINT_NAMES}, f'{path} row {number}')
        if 'time' not in row:
            raise ValueError(f'{path} row {number}: missing time')
        times.append(read_number(row['time'], f'{path} row {number} time', finite=False))
        for key in SETPOINT_NAMES:
            if row.get(key) is not None:
                current[key] = read_number(row[key], f'{path} row {number} {key}', finite=False)
            columns[key].append(current[key])
    if times[0] > 0.0:
        times.insert(0, 0.0)
        for key in SETPOINT_NAMES:
            columns[key].insert(0, getattr(initial, key))
    if any(b <= a for a, b in zip(times, times[1:])):
        raise ValueError(f'{path}: times must be strictly increasing, got {times}')

    def axis(key):
        values = columns[key]
        keep = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]]
        return AxisSchedule([times[i] for i in keep], [values[i] for i in keep])

    return Schedule(**{key: axis(key) for key in SETPOINT_NAMES})


def load_schedule_file(path: os.PathLike, initial: Setpoints) -> Schedule:
    """
    Read a custom set-point schedule from a CSV or YAML file.

    CSV: a header ``time,speed,heading,depth`` then one row per change
    (``#`` lines are comments).  YAML: a list of maps with the same keys.  An
    empty cell or a missing key holds the previous value; before the first row
    (and for columns never given) the set point is ``initial``.  Units: s, m/s,
    rad (compass), m (positive down).  Each row's values hold until the next.

    :param path: ``.csv``, ``.yaml`` or ``.yml`` file.
    :param initial: set points before the first row (usually the initial state).
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f'schedule file {path} does not exist')
    readers = {'.csv': lambda path: read_csv_rows(path, 'time,speed,heading,depth'),
               '.yaml': _read_yaml, '.yml': _read_yaml}
    reader = readers.get(path.suffix.lower())
    if reader is None:
        raise ValueError(f'{path}: schedule files must end in {", ".join(readers)}')
    rows = reader(path)
    if not isinstance(rows, list):
        raise ValueError(f'{path}: expected a list of rows with time, speed, heading, depth')
    return _schedule_from_rows(rows, initial, path)


def custom_scenario(path: os.PathLike, initial: Setpoints,
                    duration: Optional[float] = None, settle_time: float = 120.0) -> Scenario:
    """
    Scenario from a custom schedule file (see :func:`load_schedule_file`).

    :param path: the schedule file.
    :param initial: initial speed (m/s), heading (rad) and depth (m).
    :param duration: run length (s); default: the last change + ``settle_time``.
    :param settle_time: time (s) left after the last change when ``duration`` is None.
    """
    schedule = load_schedule_file(path, initial)
    if duration is None:
        duration = schedule.last_change() + settle_time
    return Scenario(name=Path(path).stem, duration=duration, initial=initial,
                    schedule=schedule, description=f'custom schedule {path}')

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
The headless closed loop: a plant flown by the autopilot over a scenario.

:func:`simulate` is the one definition of the loop; the ROS lockstep plant
node reproduces exactly its sequence of calls (see its docstring), so a ROS
run and a headless run of the same scenario give the same trajectory.
"""

from dataclasses import dataclass, field
import math
from operator import attrgetter
import time as wall_clock
from typing import Any, Callable, Mapping, Optional, Tuple, Union

import numpy as np

from . import frames
from .autopilot import Autopilot, AXES, COMMAND_FIELDS, match_plant, SETPOINT_FIELDS
from .config import load_params
from .plants import initial_state, make_plant
from .scenarios import load_scenario, Scenario, SETPOINT_NAMES, SETPOINT_STATE_FIELDS
from .trajectory_log import empty_log
from .vehicle import Plant, Setpoints, STATE_FIELDS, VehicleState

#: Relative tolerance for a duration to be a whole number of control periods.
_PERIOD_TOLERANCE = 1e-9

#: How many times :func:`simulate` reports progress over a run.
PROGRESS_REPORTS = 100

_state_values = attrgetter(*STATE_FIELDS)
_command_values = attrgetter(*(COMMAND_FIELDS[axis] for axis in AXES))


@dataclass(frozen=True, eq=False)
class Trajectory:
    """
    Log of a closed-loop run, one row per control instant t_k = k Ts, k = 0 .. n-1.

    Row k holds what the loop saw and did at t_k: ``state`` the true state
    and ``measured`` the state the autopilot was given (both in
    :data:`~auv_mpc_ros.core.vehicle.STATE_FIELDS` order), ``setpoints`` the
    set points (speed m/s, heading rad, depth m), ``commands`` the commands
    held over [t_k, t_k + Ts) (thrust N, rudder rad, stern plane rad), and
    per axis in :data:`~auv_mpc_ros.core.autopilot.AXES` order ``status``
    (StepStatus value), ``solve_time`` (s), ``active_constraints`` and
    ``slack`` (state-constraint softening), and ``unreachable`` (the set point
    reported unreachable, the input pinned at a limit; all False if not logged).
    ``final_state`` is the true
    state at t_n = n Ts, after the last command.  ``current`` is the plant's
    constant NED current (m/s; zero if not known): the speed axis' output is the
    surge speed through the water, as its set point.
    """

    scenario: Scenario
    plant_name: str
    control_period: float
    plant_dt: float
    time: np.ndarray
    state: np.ndarray
    measured: np.ndarray
    setpoints: np.ndarray
    commands: np.ndarray
    status: np.ndarray
    solve_time: np.ndarray
    active_constraints: np.ndarray
    slack: np.ndarray
    final_state: np.ndarray
    wall_time: float = field(default=0.0)
    unreachable: Optional[np.ndarray] = None
    current: Optional[np.ndarray] = None

    #: Names of the per-instant arrays, in the order :meth:`same_as` compares them.
    ARRAYS = ('time', 'state', 'measured', 'setpoints', 'commands', 'status',
              'active_constraints', 'slack', 'final_state')

    def __post_init__(self):
        if self.unreachable is None:  # a log without the flags (e.g. from diagnostics)
            object.__setattr__(self, 'unreachable',
                               np.zeros(self.status.shape, dtype=bool))
        object.__setattr__(self, 'current', np.zeros(3) if self.current is None
                           else np.asarray(self.current, dtype=float))

    @property
    def n_steps(self) -> int:
        """Return the number of control instants."""
        return self.time.shape[0]

    @property
    def duration(self) -> float:
        """Return the simulated time (s), n Ts."""
        return self.n_steps * self.control_period

    @property
    def real_time_factor(self) -> float:
        """Return simulated seconds per wall-clock second (inf if not timed)."""
        return self.duration / self.wall_time if self.wall_time > 0.0 else math.inf

    def field(self, name: str, measured: bool = False) -> np.ndarray:
        """Column of the true (or measured) state field ``name`` over the run."""
        if name not in STATE_FIELDS:
            raise ValueError(f'unknown state field {name!r}; expected one of {STATE_FIELDS}')
        log = self.measured if measured else self.state
        return log[:, STATE_FIELDS.index(name)]

    def _axis_index(self, axis: str) -> int:
        if axis not in AXES:
            raise ValueError(f'unknown axis {axis!r}; expected one of {AXES}')
        return AXES.index(axis)

    def output(self, axis: str) -> np.ndarray:
        """
        Return the true controlled output of ``axis``: u (m/s), yaw (rad) or depth (m).

        The speed is through the water: u over ground minus the current along the body x axis.
        """
        self._axis_index(axis)
        output = self.field(SETPOINT_STATE_FIELDS[SETPOINT_FIELDS[axis]])
        if axis != 'speed' or not self.current.any():
            return output
        north, east, down = self.current.tolist()
        yaw, pitch = self.field('yaw'), self.field('pitch')
        return output - (np.cos(pitch) * (np.cos(yaw) * north + np.sin(yaw) * east)
                         - np.sin(pitch) * down)

    def setpoint(self, axis: str) -> np.ndarray:
        """Set point of ``axis`` over the run."""
        return self.setpoints[:, self._axis_index(axis)]

    def command(self, axis: str) -> np.ndarray:
        """Command of ``axis`` over the run (N or rad)."""
        return self.commands[:, self._axis_index(axis)]

    def same_as(self, other: 'Trajectory') -> bool:
        """Check that every logged array but the solve times is bitwise equal to ``other``'s."""
        return all(np.array_equal(getattr(self, name), getattr(other, name))
                   for name in self.ARRAYS)


def control_steps(duration: float, control_period: float) -> int:
    """Count the control instants in ``duration`` s; ValueError unless a positive whole number."""
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f'duration must be a positive number of seconds, got {duration}')
    n = round(duration / control_period)
    if n < 1 or abs(n * control_period - duration) > _PERIOD_TOLERANCE * max(1.0, duration):
        raise ValueError(f'duration {duration} s is not a whole number of control periods '
                         f'Ts = {control_period} s')
    return n


def start_state(plant: Plant, scenario: Scenario) -> VehicleState:
    """
    Return the state :func:`simulate` resets ``plant`` to.

    The scenario's initial speed, heading and depth, level, fins at zero and the
    plant's trim thrust for that speed (see :func:`auv_mpc_ros.core.plants.initial_state`).
    """
    return initial_state({f'initial.{name}': getattr(scenario.initial, name)
                          for name in SETPOINT_NAMES}, plant)


def simulate(plant: Plant, autopilot: Autopilot, scenario: Scenario,
             duration: Optional[float] = None, plant_name: str = '',
             progress: Optional[Callable[[int, int], None]] = None,
             through_odometry: bool = False,
             guidance: Optional[Callable[[int, VehicleState], Setpoints]] = None) -> Trajectory:
    """
    Fly ``plant`` with ``autopilot`` over ``scenario`` and log every control instant.

    The loop, with Ts = ``autopilot.control_period`` and n = duration / Ts:

    1. ``plant.reset(start_state(plant, scenario))`` (time 0, noise re-seeded),
       then ``autopilot.reset()``.
    2. For k = 0 .. n-1, at t_k = k * Ts (computed as a product, never summed):
       ``measured = plant.measure()`` (the autopilot sees it through
       :func:`~auv_mpc_ros.core.frames.through_odometry` if asked);
       ``setpoints = scenario.schedule`` at t_k (``Schedule.sample``);
       ``commands, results = autopilot.step(measured, setpoints)``;
       log row k (true state before the step, measured, set points,
       commands, per-axis status / solve time / active constraints / slack);
       ``plant.step(commands, Ts)`` (the plant integrates at its own dt).
    3. ``final_state`` is the true state after the last ``plant.step``.

    Nothing else touches the plant or the autopilot, so the same sequence of
    calls (one measure, one autopilot step, one plant step per period) gives a
    bitwise identical trajectory for a deterministic plant and autopilot.

    :param plant: the vehicle (any :class:`~auv_mpc_ros.core.vehicle.Plant`).
    :param autopilot: the three axis controllers.
    :param scenario: set-point schedule, initial condition and duration.
    :param duration: run length (s) instead of ``scenario.duration``; a whole
        number of control periods.
    :param plant_name: recorded in the trajectory (for plots and reports).
    :param progress: called as ``progress(k, n)`` about
        :data:`PROGRESS_REPORTS` times, after step k of n.
    :param through_odometry: give the autopilot the measured state as the ROS
        controllers receive it (attitude through a quaternion), so that the
        trajectory equals the ROS lockstep run bit for bit.
    :param guidance: set points of instant k from the state the autopilot
        sees, ``guidance(k, seen)``, instead of the scenario's schedule (a
        mission: :mod:`auv_mpc_ros.core.survey`).
    """
    period = autopilot.control_period
    n = control_steps(scenario.duration if duration is None else duration, period)
    log = empty_log(n)  # first: ValueError if the run is too long to log in memory
    times = np.arange(n) * period
    log['setpoints'][:] = scenario.schedule.sample(times)
    setpoint_rows = log['setpoints'].tolist()
    state_log, measured_log, command_log = log['state'], log['measured'], log['commands']
    status_log, solve_log = log['status'], log['solve_time']
    active_log, slack_log = log['active_constraints'], log['slack']
    unreachable_log = np.zeros((n, len(AXES)), dtype=bool)
    report_every = max(1, n // PROGRESS_REPORTS)

    start = wall_clock.perf_counter()
    plant.reset(start_state(plant, scenario))
    autopilot.reset()
    state = plant.state
    for k in range(n):
        measured = plant.measure()
        seen = frames.through_odometry(measured) if through_odometry else measured
        if guidance is None:
            setpoint = Setpoints(*setpoint_rows[k])
        else:
            setpoint = guidance(k, seen)
            log['setpoints'][k] = (setpoint.speed, setpoint.heading, setpoint.depth)
        commands, results = autopilot.step(seen, setpoint)
        state_log[k] = _state_values(state)
        measured_log[k] = _state_values(measured)
        command_log[k] = _command_values(commands)
        for j, axis in enumerate(AXES):
            result = results[axis]
            status_log[k, j] = result.status.value
            solve_log[k, j] = result.solve_time
            active_log[k, j] = result.active_constraints
            slack_log[k, j] = result.slack
            unreachable_log[k, j] = result.unreachable
        state = plant.step(commands, period)
        if progress is not None and ((k + 1) % report_every == 0 or k + 1 == n):
            progress(k + 1, n)
    wall_time = wall_clock.perf_counter() - start
    return Trajectory(
        scenario=scenario, plant_name=plant_name, control_period=period, plant_dt=plant.dt,
        time=times, final_state=state.to_array(), wall_time=wall_time,
        unreachable=unreachable_log, current=plant_current(plant), **log)


def plant_current(plant: Plant) -> np.ndarray:
    """Return the constant NED current of ``plant`` (m/s), zero for a plant without one."""
    current = getattr(plant, 'current', None)
    return np.zeros(3) if current is None else np.asarray(current.ned(), dtype=float)


def build_closed_loop(params: Mapping[str, Mapping[str, Any]], plant_name: Optional[str] = None,
                      seed: Optional[int] = None, match_models: bool = True,
                      build_autopilot: Callable[[Mapping], Autopilot] = Autopilot.from_params
                      ) -> Tuple[Plant, Autopilot, str]:
    """
    Build the plant and the autopilot of a params file.

    :param params: :func:`~auv_mpc_ros.core.config.load_params` output.
    :param plant_name: ``linear`` or ``remus100`` instead of ``plant_simulator.plant``.
    :param seed: sensor-noise seed instead of ``plant_simulator.seed``.
    :param match_models: fly the plant with its own fin models
        (:func:`~auv_mpc_ros.core.autopilot.match_plant`); False keeps the params'
        ``model.*`` choices, e.g. to study model mismatch.
    :param build_autopilot: builds the autopilot of the (matched) params, e.g.
        :func:`~auv_mpc_ros.core.autopilot_cache.cached_autopilot`.
    :return: (plant, autopilot, plant name).
    """
    plant_params = dict(params['plant_simulator'])
    if plant_name is not None:
        plant_params['plant'] = plant_name
    if seed is not None:
        plant_params['seed'] = seed
    plant = make_plant(plant_params, params.get('speed_controller'))
    if match_models:
        params = match_plant(params, plant_params['plant'])
    return plant, build_autopilot(params), plant_params['plant']


def run_scenario(scenario: Union[str, Scenario], plant_name: Optional[str] = None,
                 params: Optional[Mapping[str, Mapping[str, Any]]] = None,
                 duration: Optional[float] = None, seed: Optional[int] = None,
                 progress: Optional[Callable[[int, int], None]] = None,
                 through_odometry: bool = False) -> Trajectory:
    """
    Simulate a scenario (by name, with the plant's overrides, or given) on a fresh closed loop.

    :param scenario: a name from ``config/scenarios.yaml`` or a :class:`Scenario`.
    :param plant_name: ``linear`` or ``remus100``; default ``plant_simulator.plant``.
    :param params: params-file contents; default :func:`load_params` of the shipped file.
    :param duration: run length (s) instead of the scenario's.
    :param seed: sensor-noise seed instead of ``plant_simulator.seed``.
    :param progress: passed to :func:`simulate`, as is ``through_odometry``.
    """
    params = load_params() if params is None else params
    plant, autopilot, plant_name = build_closed_loop(params, plant_name, seed)
    if isinstance(scenario, str):
        scenario = load_scenario(scenario, plant_name)
    return simulate(plant, autopilot, scenario, duration=duration, plant_name=plant_name,
                    progress=progress, through_odometry=through_odometry)

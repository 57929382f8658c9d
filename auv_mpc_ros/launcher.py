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
``auv_mpc_launch``: the plant and the three controllers, a mission, a log.

By default the four nodes run in this process on one SingleThreadedExecutor
(the composed.py pattern; ``--executor events`` takes rclpy's experimental
EventsExecutor instead, about twice as fast); ``--processes`` starts them as child processes
that talk over DDS on loopback.  A :class:`Mission` node publishes the
latched set points (held values or a scenario schedule), records every
control instant from the topics, prints a status line, and on exit the run
is written as CSV + PNG with the headless simulator's writers.
"""

import argparse
from dataclasses import replace
import functools
import json
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any, Dict, List, Mapping, Optional, Sequence

from auv_mpc_ros.core.autopilot import AXES, COMMAND_FIELDS, match_plant, node_name
from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.controller import StepResult, StepStatus
from auv_mpc_ros.core.metrics import metrics_table, params_limits, run_report, \
    trajectory_metrics
from auv_mpc_ros.core.plotting import plot_trajectory, write_csv
from auv_mpc_ros.core.scenarios import (AxisSchedule, load_scenario, Scenario, scenario_names,
                                        Schedule, SETPOINT_NAMES)
from auv_mpc_ros.core.simulation import control_steps, Trajectory
from auv_mpc_ros.core.vehicle import Setpoints, STATE_FIELDS
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.params import ParameterError, PLANT_NODE, spin_until
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: Seconds between two status lines.
STATUS_PERIOD = 1.0
#: Seconds a child process gets to exit after SIGINT before it is killed.
CHILD_GRACE = 10.0
#: Module (and argument) that runs each node as a child process.
CHILD_COMMANDS = {PLANT_NODE: ['auv_mpc_ros.nodes.plant_simulator'],
                  **{node_name(axis): ['auv_mpc_ros.nodes.controller_node', axis]
                     for axis in AXES}}
#: Executors of the in-process mode by ``--executor`` name.
EXECUTORS = {'single': SingleThreadedExecutor, 'events': EventsExecutor}
#: The mission's /diagnostics subscription: deep, three controllers report each instant.
_DIAGNOSTICS_LOG_QOS = qos.reliable(100)
_NANOSECONDS = 1e9


def held_scenario(initial: Setpoints, setpoints: Setpoints, duration: float) -> Scenario:
    """Return a scenario that holds ``setpoints`` from t = 0, starting from ``initial``."""
    return Scenario(name='held', duration=duration, initial=initial,
                    schedule=Schedule(*(AxisSchedule.constant(getattr(setpoints, name))
                                        for name in SETPOINT_NAMES)),
                    description='set points held from the command line')


def node_overrides(scenario: Scenario, sim_time: bool, params_file: os.PathLike,
                   plant: Optional[str] = None) -> Dict[str, List[Parameter]]:
    """
    Parameter overrides per node name: lockstep, the plant, its start, matched models.

    Lockstep controllers are driven by the stamps of the states they receive, so
    they need no /clock subscription (``use_sim_time`` stays false).  The
    controllers' models are those :func:`plant_params` matches to the plant
    (only the values that differ from ``params_file``).
    """
    params = load_params(params_file)
    matched = plant_params(params_file, plant)
    overrides = {node: [Parameter('lockstep', value=sim_time)] + [
        Parameter(name, value=value) for name, value in matched[node].items()
        if params[node].get(name) != value] for node in CHILD_COMMANDS}
    overrides[PLANT_NODE] += [
        Parameter(f'initial.{name}', value=float(getattr(scenario.initial, name)))
        for name in SETPOINT_NAMES]
    if plant is not None:
        overrides[PLANT_NODE].append(Parameter('plant', value=plant))
    return overrides


def plant_params(params_file: os.PathLike,
                 plant: Optional[str] = None) -> Dict[str, Dict[str, Any]]:
    """
    Return the params of ``params_file`` with the controllers' models matched to the plant.

    The steering and depth MPC models are those the headless simulator flies
    ``plant`` with (:func:`~auv_mpc_ros.core.autopilot.match_plant`); ``plant``
    defaults to the file's ``plant_simulator.plant``.
    """
    params = load_params(params_file)
    return match_plant(params, plant or params[PLANT_NODE]['plant'])


def build_nodes(context: Context, params_file: os.PathLike, scenario: Scenario,
                sim_time: bool = True, plant: Optional[str] = None,
                namespace: str = qos.NAMESPACE) -> Dict[str, Node]:
    """
    Create the plant and the three controllers with the params file loaded.

    :param context: rclpy context the nodes belong to.
    :param params_file: ROS 2 params file (``/**/<node>`` sections), given to
        every node as ``--params-file``, plus the overrides of :func:`node_overrides`.
    :param scenario: gives the plant's initial speed, heading and depth.
    :param sim_time: lockstep sim time (the plant publishes /clock) or real time.
    :param plant: ``linear`` or ``remus100`` instead of the params file's choice.
    :param namespace: namespace of all four nodes.
    :return: nodes by name (``plant_simulator`` and ``<axis>_controller``).
    """
    overrides = node_overrides(scenario, sim_time, params_file, plant)
    cli_args = ['--ros-args', '--params-file', str(params_file)]
    nodes: Dict[str, Node] = {PLANT_NODE: PlantSimulator(
        namespace=namespace, speed_params=load_params(params_file)[node_name('speed')],
        context=context, cli_args=cli_args, parameter_overrides=overrides[PLANT_NODE])}
    for axis in AXES:
        nodes[node_name(axis)] = ControllerNode(
            axis, namespace=namespace, context=context, cli_args=cli_args,
            parameter_overrides=overrides[node_name(axis)])
    return nodes


class Mission(Node):
    """
    Publishes the set points of a scenario and logs the run, one row per control instant.

    Row k holds t_k = k Ts, the true and measured state, the set points, the
    commands held over [t_k, t_k + Ts) and the controllers' step results, as
    :func:`~auv_mpc_ros.core.simulation.simulate` logs them.  In-process in
    lockstep, :meth:`on_instant` runs as the plant's instant hook: it logs row
    k - 1 from the nodes themselves and publishes the set points of t_k before
    the state of t_k goes out.  Otherwise (``from_topics``) the log is read
    from the topics: the measured state only (``state`` = ``measured``); in
    lockstep the commands and results from /diagnostics (stamped with their
    instant) and the set points of t_(k+1) go out once the three statuses of
    t_k are in, just before the plant integrates (so, across processes, a
    set-point change may reach the controllers one period late); in real time
    the latest commands and :meth:`publish_setpoints` is called by the
    launcher with the elapsed time.

    :param scenario: schedule, initial condition and duration.
    :param control_period: Ts (s).
    :param capacity: rows to preallocate (grows by doubling for open-ended runs).
    :param lockstep: the plant runs in lockstep (one odom per instant).
    :param from_topics: log from the topics instead of :meth:`on_instant`.
    """

    def __init__(self, scenario: Scenario, control_period: float, capacity: int,
                 lockstep: bool = True, from_topics: bool = False,
                 namespace: str = qos.NAMESPACE, **kwargs):
        """Create the set-point publishers, the log and, if ``from_topics``, the subscriptions."""
        super().__init__('mission', namespace=namespace, start_parameter_services=False,
                         **kwargs)
        self.scenario = scenario
        self.control_period = control_period
        self.lockstep = lockstep
        self._setpoint_publishers = {
            axis: self.create_publisher(Float64, qos.SETPOINT_TOPICS[axis], qos.SETPOINT_QOS)
            for axis in AXES}
        self._published: Optional[Setpoints] = None
        n_fields, n_axes = len(STATE_FIELDS), len(AXES)
        columns = {
            'state': ((n_fields,), float), 'measured': ((n_fields,), float),
            'setpoints': ((n_axes,), float), 'commands': ((n_axes,), float),
            'status': ((n_axes,), np.int8), 'solve_time': ((n_axes,), float),
            'active_constraints': ((n_axes,), np.int32), 'slack': ((n_axes,), float),
            'answered': ((n_axes,), bool)}
        # Rows never seen (a lagging subscriber loses samples) stay NaN.
        self._log = {name: np.full((capacity, *shape), math.nan) if dtype is float
                     else np.zeros((capacity, *shape), dtype=dtype)
                     for name, (shape, dtype) in columns.items()}
        self._time = np.arange(capacity) * control_period
        self._published_time = -math.inf
        self.rows = 0           # rows opened
        self.complete = 0       # rows fully logged
        self.final_state: Optional[np.ndarray] = None
        self._odom_stamp = self._actuator_stamp = -1
        self._first_stamp: Optional[int] = None
        self._actuators = (0.0, 0.0, 0.0)
        if from_topics:
            self.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom, qos.STATE_QOS)
            self.create_subscription(JointState, qos.ACTUATORS_TOPIC, self._on_actuators,
                                     qos.STATE_QOS)
            if not lockstep:
                for j, axis in enumerate(AXES):
                    self.create_subscription(
                        Float64, qos.COMMAND_TOPICS[axis],
                        functools.partial(self._on_command, j), qos.COMMAND_QOS)
            self.create_subscription(DiagnosticArray, qos.DIAGNOSTICS_TOPIC,
                                     self._on_diagnostics, _DIAGNOSTICS_LOG_QOS)
        # /diagnostics is global: only the controllers of this namespace count.
        prefix = self.get_namespace().rstrip('/')
        self._axis_of = {f'{prefix}/{node_name(axis)}': j for j, axis in enumerate(AXES)}
        self.publish_setpoints(0.0)

    def publish_setpoints(self, t: float) -> None:
        """Publish the scheduled set points of ``t`` (s) that changed; never back in time."""
        if t < self._published_time:
            return
        self._published_time = t
        setpoints = self.scenario.schedule.at(t)
        for name in SETPOINT_NAMES:
            value = getattr(setpoints, name)
            if self._published is None or getattr(self._published, name) != value:
                self._setpoint_publishers[qos.SETPOINT_AXES[name]].publish(Float64(data=value))
        self._published = setpoints

    def on_instant(self, plant: PlantSimulator, controllers: Sequence[ControllerNode],
                   t: float) -> None:
        """
        Instant hook of an in-process lockstep run (see the class docstring).

        :param plant: the plant node; at t_k it still holds the commands of t_(k-1).
        :param controllers: the three controller nodes (their last results are of t_(k-1)).
        """
        if plant.instant > 0:
            row = self._open_row(plant.instant - 1)
            log = self._log
            log['state'][row] = plant.instant_state.to_array()
            log['measured'][row] = plant.instant_measured.to_array()
            log['commands'][row] = [getattr(plant.commands, COMMAND_FIELDS[axis])
                                    for axis in AXES]
            for controller in controllers:
                self._record_result(row, AXES.index(controller.axis), controller.last_result)
            self.complete = row + 1
            self.final_state = plant.plant.state.to_array()
        self.publish_setpoints(t)

    def _record_result(self, row: int, j: int, result: Optional[StepResult]) -> None:
        if result is None:
            return
        log = self._log
        log['status'][row, j] = result.status.value
        log['solve_time'][row, j] = result.solve_time
        log['active_constraints'][row, j] = result.active_constraints
        log['slack'][row, j] = result.slack

    def _open_row(self, row: int, t: Optional[float] = None) -> int:
        while row >= self._time.shape[0]:
            self._log = {name: np.concatenate([column, np.full_like(column, math.nan)
                                               if column.dtype == float
                                               else np.zeros_like(column)])
                         for name, column in self._log.items()}
            self._time = np.arange(2 * self._time.shape[0]) * self.control_period
        self._time[row] = row * self.control_period if t is None else t
        self._log['setpoints'][row] = [getattr(self._published, name)
                                       for name in SETPOINT_NAMES]
        self.rows = max(self.rows, row + 1)
        return row

    def _on_odom(self, message: Odometry) -> None:
        stamp = conversions.nanoseconds(message.header.stamp)
        if stamp == self._odom_stamp:
            return  # a repeat of a lockstep instant
        try:
            state = conversions.odometry_to_state(message)
        except ValueError:
            return
        self._odom_stamp = stamp
        if self._first_stamp is None:
            self._first_stamp = stamp
        if self.lockstep:
            # Row k is the instant of the stamp; a state of t_(k+1) means the plant had
            # every command of t_k, so rows 0 .. k are complete.
            row = self._open_row(round(stamp / _NANOSECONDS / self.control_period))
            self.complete = row
            self.publish_setpoints(row * self.control_period)  # unless already sent
        else:
            elapsed = (stamp - self._first_stamp) / _NANOSECONDS
            if elapsed < self.rows * self.control_period:
                return  # real time: one row per control period
            row = self._open_row(self.rows, elapsed)
            self._log['commands'][row] = self._log['commands'][row - 1] if row else math.nan
            self.complete = row
        self._odom_state = state.to_array()
        self._complete_measured()

    def _on_actuators(self, message: JointState) -> None:
        try:
            self._actuators = conversions.actuator_values(message)
        except ValueError:
            return
        self._actuator_stamp = conversions.nanoseconds(message.header.stamp)
        self._complete_measured()

    def _complete_measured(self) -> None:
        if self.rows == 0 or (self.lockstep and self._odom_stamp != self._actuator_stamp):
            return
        values = self._odom_state.copy()
        for name, value in zip(('rudder', 'stern_plane', 'thrust'), self._actuators):
            values[STATE_FIELDS.index(name)] = value
        row = self.rows - 1
        self._log['measured'][row] = self._log['state'][row] = values
        self.final_state = values

    def _on_command(self, j: int, message: Float64) -> None:
        if self.rows > 0:  # real time: the latest command of each axis
            self._log['commands'][self.rows - 1, j] = message.data

    def _on_diagnostics(self, message: DiagnosticArray) -> None:
        row = self.rows - 1
        if self.lockstep:  # the stamp is the instant's
            row = round(conversions.nanoseconds(message.header.stamp) / _NANOSECONDS
                        / self.control_period)
        if not 0 <= row < self.rows:
            return
        for status in message.status:
            j = self._axis_of.get(status.name)
            values = {value.key: value.value for value in status.values}
            if j is None or 'status' not in values:
                continue
            result = StepResult(
                input=float(values['command']), status=StepStatus[values['status']],
                active_constraints=int(values['active_constraints']),
                solve_time=float(values['solve_time_ms']) * 1e-3, slack=float(values['slack']))
            self._record_result(row, j, result)
            # The set point the controller flew with, also one from another publisher
            # (e.g. auv_mpc_setpoint), not just the one this mission sent.
            try:
                self._log['setpoints'][row, j] = float(values.get('setpoint', 'nan'))
            except ValueError:
                pass
            if self.lockstep:  # the command of the instant, exactly (repr in the status)
                self._log['commands'][row, j] = result.input
                answered = self._log['answered'][row]
                answered[j] = True
                if answered.all():  # the plant is about to start t_(k+1)
                    self.publish_setpoints((row + 1) * self.control_period)

    def latest(self) -> Optional[tuple]:
        """Return (time s, measured state) of the newest row, None before the first."""
        if self.rows == 0:
            return None
        return self._time[self.rows - 1], self._log['measured'][self.rows - 1]

    def trajectory(self, plant_name: str, plant_dt: float, wall_time: float,
                   rows: Optional[int] = None) -> Trajectory:
        """Return the first ``rows`` complete rows (default all) as a Trajectory."""
        n = self.complete if rows is None else min(rows, self.complete)
        log = {name: column[:n] for name, column in self._log.items()}
        scenario = replace(self.scenario, duration=max(n, 1) * self.control_period)
        final = self._log['state'][n] if n < self.rows and self.lockstep else self.final_state
        return Trajectory(
            scenario=scenario, plant_name=plant_name, control_period=self.control_period,
            plant_dt=plant_dt, time=self._time[:n], state=log['state'],
            measured=log['measured'], setpoints=log['setpoints'], commands=log['commands'],
            status=log['status'], solve_time=log['solve_time'],
            active_constraints=log['active_constraints'], slack=log['slack'],
            final_state=final, wall_time=wall_time)


def status_line(t: float, state: np.ndarray, setpoints: Setpoints) -> str:
    """Format the status line: time, depth, heading, speed against their set points."""
    value = dict(zip(STATE_FIELDS, state))
    return (f't {t:8.1f} s | depth {value["down"]:7.2f} / {setpoints.depth:6.2f} m | '
            f'heading {math.degrees(value["yaw"]):7.2f} / {math.degrees(setpoints.heading):7.2f}'
            f' deg | speed {value["u"]:5.2f} / {setpoints.speed:4.2f} m/s')


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    """Parse the command line of ``auv_mpc_launch`` (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='auv_mpc_launch',
        description='Run the AUV plant and its three MPC autopilots, in one process or four.')
    parser.add_argument('--params-file', type=Path, default=None,
                        help='ROS 2 params file (default: the installed config/auv_mpc.yaml)')
    parser.add_argument('--scenario', choices=scenario_names(), default=None,
                        help='scenario of config/scenarios.yaml (else hold set points)')
    parser.add_argument('--depth', type=float, help='held depth set point (m, positive down)')
    parser.add_argument('--heading', type=float,
                        help='held compass heading set point (rad, 0 = north, clockwise)')
    parser.add_argument('--deg', action='store_true', help='--heading is in degrees')
    parser.add_argument('--speed', type=float, help='held surge speed set point (m/s)')
    parser.add_argument('--plant', choices=('linear', 'remus100'), default=None,
                        help='plant model (default: the params file)')
    parser.add_argument('--duration', type=float, default=None,
                        help='run length (s; default: the scenario, else until Ctrl-C)')
    clock = parser.add_mutually_exclusive_group()
    clock.add_argument('--sim-time', dest='sim_time', action='store_true', default=True,
                       help='lockstep simulated time, as fast as possible (default)')
    clock.add_argument('--real-time', dest='sim_time', action='store_false',
                       help='real time: the plant on a steady clock, controllers at 5 Hz')
    parser.add_argument('--executor', choices=sorted(EXECUTORS), default='single',
                        help='in-process executor: single (SingleThreadedExecutor, default) '
                             'or events (rclpy.experimental.EventsExecutor)')
    parser.add_argument('--processes', action='store_true',
                        help='run the four nodes as child processes (DDS over loopback)')
    parser.add_argument('--namespace', default='/' + qos.NAMESPACE, help='node namespace')
    parser.add_argument('--out', type=Path, default=None,
                        help='directory for trajectory.csv and the PNG plots')
    parser.add_argument('--quiet', action='store_true', help='no status line')
    args = parser.parse_args(argv)
    if args.scenario is not None and any(
            getattr(args, name) is not None for name in SETPOINT_NAMES):
        parser.error('give either --scenario or held set points, not both')
    for name in ('duration', *SETPOINT_NAMES):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            parser.error(f'--{name} must be a finite number, got {value}')
    if args.duration is not None and args.duration <= 0.0:
        parser.error(f'--duration must be positive, got {args.duration}')
    if args.deg and args.heading is not None:
        args.heading = math.radians(args.heading)
    return args


def mission_scenario(args: argparse.Namespace, params: Mapping, plant: str) -> Scenario:
    """
    Return the ``--scenario`` or the held set points (unset ones hold the start).

    An open-ended run (held set points, no ``--duration``) gets a one-period
    scenario: the log records the duration actually flown.
    """
    if args.scenario is not None:
        return load_scenario(args.scenario, plant)
    start = Setpoints(**{name: float(params[PLANT_NODE][f'initial.{name}'])
                         for name in SETPOINT_NAMES})
    held = Setpoints(**{name: getattr(start, name) if getattr(args, name) is None
                        else getattr(args, name) for name in SETPOINT_NAMES})
    period = params[node_name(AXES[0])]['control_period']
    return held_scenario(start, held, args.duration or period)


class _Run:
    """Shared state of one launcher run (either mode)."""

    def __init__(self, args: argparse.Namespace, params_file: Path):
        self.args = args
        self.params_file = params_file
        self.params = load_params(params_file)
        self.plant = args.plant or self.params[PLANT_NODE]['plant']
        self.scenario = mission_scenario(args, self.params, self.plant)
        self.period = self.params[node_name(AXES[0])]['control_period']
        open_ended = args.duration is None and args.scenario is None
        duration = args.duration if args.duration is not None else self.scenario.duration
        self.steps = None if open_ended else control_steps(duration, self.period)
        self.duration = math.inf if open_ended else duration
        self.stop_requested = False
        self._next_status = 0.0

    def request_stop(self, signum: int, frame) -> None:
        """Signal handler (SIGINT, SIGTERM): end the run at the next spin."""
        self.stop_requested = True

    def done(self, mission: Mission, wall_elapsed: float) -> bool:
        if self.stop_requested:
            return True
        if self.steps is None:
            return False
        if self.args.sim_time:
            return mission.complete >= self.steps
        return wall_elapsed >= self.duration

    def status(self, mission: Mission, force: bool = False) -> None:
        now = time.monotonic()
        latest = mission.latest()
        if self.args.quiet or latest is None or (now < self._next_status and not force):
            return
        self._next_status = now + STATUS_PERIOD
        t, state = latest
        print('\r' + status_line(t, state, mission.scenario.schedule.at(t)), end='',
              file=sys.stderr, flush=True)

    def finish(self, mission: Mission, wall_time: float) -> None:
        if not self.args.quiet:
            print(file=sys.stderr)
        rows = mission.complete if self.steps is None else min(mission.complete, self.steps)
        if self.args.out is None or rows == 0:
            return
        trajectory = mission.trajectory(self.plant, self.params[PLANT_NODE]['integration_step'],
                                        wall_time, rows)
        self.args.out.mkdir(parents=True, exist_ok=True)
        limits = params_limits(self.params)
        write_csv(trajectory, self.args.out / 'trajectory.csv')
        plot_trajectory(trajectory, self.args.out, limits)
        missing = int(np.isnan(trajectory.measured[:, 0]).sum())
        if not missing:  # as auv_mpc_sim: metrics.json and the table
            metrics = trajectory_metrics(trajectory, limits)
            with open(self.args.out / 'metrics.json', 'w') as stream:
                json.dump(run_report(trajectory, metrics), stream, indent=2)
            print(metrics_table(metrics), file=sys.stderr)
        print(f'wrote {rows} control instants to {self.args.out}'
              + (f' ({missing} not received: the log fell behind; no metrics)'
                 if missing else ''), file=sys.stderr)


def _spin(run: _Run, executor: Executor, mission: Mission,
          plant: Optional[PlantSimulator] = None) -> float:
    start = time.monotonic()
    while (rclpy.ok(context=mission.context) and not (plant is not None and plant.stopped)
           and not run.done(mission, time.monotonic() - start)):
        executor.spin_once(timeout_sec=0.1)
        if not run.args.sim_time:
            mission.publish_setpoints(time.monotonic() - start)
        run.status(mission)
    run.status(mission, force=True)
    return time.monotonic() - start


def compose(context: Context, params_file: os.PathLike, scenario: Scenario,
            sim_time: bool = True, plant: Optional[str] = None,
            namespace: str = qos.NAMESPACE, capacity: int = 1024,
            executor_kind: str = 'single'):
    """
    Put the four nodes and a :class:`Mission` on one executor (not spun yet).

    ``executor_kind`` names one of :data:`EXECUTORS`.
    In lockstep the mission publishes the set points of each instant from the
    plant's instant hook.  Returns (nodes by name incl. ``mission``, executor).
    """
    nodes = build_nodes(context, params_file, scenario, sim_time, plant, namespace)
    period = load_params(params_file)[node_name(AXES[0])]['control_period']
    mission = Mission(scenario, period, capacity, sim_time, from_topics=not sim_time,
                      namespace=namespace, context=context)
    if sim_time:
        nodes[PLANT_NODE].add_instant_hook(functools.partial(
            mission.on_instant, nodes[PLANT_NODE], [nodes[node_name(axis)] for axis in AXES]))
    nodes['mission'] = mission
    executor = EXECUTORS[executor_kind](context=context)
    for node in nodes.values():
        executor.add_node(node)
    return nodes, executor


def close(executor: Executor, nodes: Mapping[str, Node]) -> None:
    """Shut the executor down and destroy the nodes (the composed.py teardown)."""
    executor.shutdown()
    for node in nodes.values():
        node.destroy_node()


def fly(context: Context, params_file: os.PathLike, scenario: Scenario, steps: int,
        plant: Optional[str] = None, namespace: str = qos.NAMESPACE,
        timeout: float = 120.0, executor_kind: str = 'single') -> Trajectory:
    """
    Fly ``steps`` control instants of ``scenario`` in lockstep in this process.

    The ROS counterpart of :func:`~auv_mpc_ros.core.simulation.simulate`;
    stops early (fewer rows) if ``timeout`` wall seconds pass first or the
    plant fails.
    """
    nodes, spinner = compose(context, params_file, scenario, True, plant, namespace,
                             steps + 1, executor_kind)
    mission: Mission = nodes['mission']
    plant_node: PlantSimulator = nodes[PLANT_NODE]
    try:
        start = time.monotonic()
        spin_until(spinner, lambda: mission.complete >= steps or plant_node.stopped, timeout)
        return mission.trajectory(plant_node.params['plant'], plant_node.plant.dt,
                                  time.monotonic() - start, steps)
    finally:
        close(spinner, nodes)


def run_in_process(run: _Run, context: Context) -> float:
    """Run the four nodes and the mission on one executor here; return the wall time (s)."""
    nodes, executor = compose(context, run.params_file, run.scenario, run.args.sim_time,
                              run.plant, run.args.namespace, (run.steps or 1024) + 1,
                              run.args.executor)
    wall_time = 0.0
    try:
        wall_time = _spin(run, executor, nodes['mission'], nodes[PLANT_NODE])
    finally:
        run.finish(nodes['mission'], wall_time)
        close(executor, nodes)
    return wall_time


def child_command(name: str, run: _Run, params_file: os.PathLike) -> List[str]:
    """Return the command line of the child process that runs node ``name``."""
    overrides = node_overrides(run.scenario, run.args.sim_time, params_file, run.plant)[name]
    parameters = [item for p in overrides for item in ('-p', f'{p.name}:={_yaml(p.value)}')]
    return [sys.executable, '-m', *CHILD_COMMANDS[name], '--ros-args',
            '--params-file', str(params_file), '-r', f'__ns:={run.args.namespace}',
            *parameters]


def _yaml(value) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def stop_children(children: Sequence[subprocess.Popen]) -> None:
    """
    SIGINT every child, wait up to :data:`CHILD_GRACE` s, then kill what is left.

    The children run in their own session, so a Ctrl-C in the terminal reaches
    only the launcher, and each child gets exactly one SIGINT from here.
    """
    for child in children:
        if child.poll() is None:
            child.send_signal(signal.SIGINT)
    deadline = time.monotonic() + CHILD_GRACE
    for child in children:
        try:
            child.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def run_processes(run: _Run, context: Context) -> float:
    """Run the four nodes as child processes, the mission here; return the wall time (s)."""
    mission = Mission(run.scenario, run.period, (run.steps or 1024) + 1, run.args.sim_time,
                      from_topics=True, namespace=run.args.namespace, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(mission)
    children: List[subprocess.Popen] = []
    wall_time = 0.0
    try:
        for name in CHILD_COMMANDS:
            children.append(subprocess.Popen(child_command(name, run, run.params_file),
                                             start_new_session=True))
        wall_time = _spin(run, executor, mission)
    finally:
        stop_children(children)
        run.finish(mission, wall_time)
        executor.shutdown()
        mission.destroy_node()
    return wall_time


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``auv_mpc_launch``; 0 on success or Ctrl-C, 2 on bad arguments."""
    argv = sys.argv if argv is None else ['auv_mpc_launch', *argv]
    args = parse_args(remove_ros_args(argv)[1:])
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        run = _Run(args, args.params_file or default_params_file())
    except (OSError, ValueError) as error:
        print(f'auv_mpc_launch: {error}', file=sys.stderr)
        return 2
    # Ctrl-C and SIGTERM only set a flag: the loop ends, the nodes are torn down
    # and the log is written while the context is still valid (rclpy's own handler
    # would invalidate it under a running callback).
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, run.request_stop)
    context = Context()
    rclpy.init(args=argv, context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        (run_processes if args.processes else run_in_process)(run, context)
    except ParameterError as error:
        print(f'auv_mpc_launch: {error}', file=sys.stderr)
        return 1
    finally:
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())

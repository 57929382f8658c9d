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
(the composed.py pattern); ``--processes`` starts them as child processes
that talk over DDS on loopback.  A :class:`Mission` node publishes the
latched set points (held values or a scenario schedule), records every
control instant from the topics, prints a status line, and on exit the run
is written as CSV + PNG with the headless simulator's writers.
"""

import argparse
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Dict, List, Mapping, Optional, Sequence

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.controller import StepResult, StepStatus
from auv_mpc_ros.core.metrics import params_limits
from auv_mpc_ros.core.plotting import plot_trajectory, write_csv
from auv_mpc_ros.core.scenarios import (AxisSchedule, load_scenario, Scenario, scenario_names,
                                        Schedule, SETPOINT_NAMES)
from auv_mpc_ros.core.simulation import control_steps, Trajectory
from auv_mpc_ros.core.vehicle import Setpoints, STATE_FIELDS
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.params import ParameterError, PLANT_NODE
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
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
_SETPOINT_AXIS = {'speed': 'speed', 'heading': 'steering', 'depth': 'depth'}
_NANOSECONDS = 1e9


def held_scenario(initial: Setpoints, setpoints: Setpoints, duration: float) -> Scenario:
    """Return a scenario that holds ``setpoints`` from t = 0, starting from ``initial``."""
    return Scenario(name='held', duration=duration, initial=initial,
                    schedule=Schedule(*(AxisSchedule.constant(getattr(setpoints, name))
                                        for name in SETPOINT_NAMES)),
                    description='set points held from the command line')


def node_overrides(scenario: Scenario, sim_time: bool,
                   plant: Optional[str] = None) -> Dict[str, List[Parameter]]:
    """Parameter overrides per node name: lockstep / sim time, the plant and its start."""
    shared = [Parameter('lockstep', value=sim_time), Parameter('use_sim_time', value=sim_time)]
    plant_overrides = [Parameter('lockstep', value=sim_time)] + [
        Parameter(f'initial.{name}', value=float(getattr(scenario.initial, name)))
        for name in SETPOINT_NAMES]
    if plant is not None:
        plant_overrides.append(Parameter('plant', value=plant))
    return {PLANT_NODE: plant_overrides, **{node_name(axis): shared for axis in AXES}}


def build_nodes(context: Context, params_file: os.PathLike, scenario: Scenario,
                sim_time: bool = True, plant: Optional[str] = None,
                namespace: str = qos.NAMESPACE) -> Dict[str, Node]:
    """
    Create the plant and the three controllers with the params file loaded.

    :param context: rclpy context the nodes belong to.
    :param params_file: ROS 2 params file (``--params-file``).
    :param scenario: gives the plant's initial speed, heading and depth.
    :param sim_time: lockstep sim time (the plant publishes /clock) or real time.
    :param plant: ``linear`` or ``remus100`` instead of the params file's choice.
    :param namespace: namespace of all four nodes.
    :return: nodes by name (``plant_simulator`` and ``<axis>_controller``).
    """
    cli_args = ['--ros-args', '--params-file', str(params_file)]
    overrides = node_overrides(scenario, sim_time, plant)
    speed_params = load_params(params_file)[node_name('speed')]
    nodes: Dict[str, Node] = {PLANT_NODE: PlantSimulator(
        namespace=namespace, speed_params=speed_params, context=context, cli_args=cli_args,
        parameter_overrides=overrides[PLANT_NODE])}
    for axis in AXES:
        nodes[node_name(axis)] = ControllerNode(
            axis, namespace=namespace, context=context, cli_args=cli_args,
            parameter_overrides=overrides[node_name(axis)])
    return nodes


class Mission(Node):
    """
    Publishes the set points of a scenario and records the run from the topics.

    Row k of the log is control instant k: the measured state (odom + actuators
    stamped k Ts), the set points, the commands that answered it and the
    controllers' diagnostics.  In lockstep the set points of t_k are published
    from the plant's instant hook (in-process, so they are in place before the
    state of t_k) or, for child processes, when all commands of t_(k-1) are in.

    :param scenario: schedule, initial condition and duration.
    :param control_period: Ts (s).
    :param capacity: rows to preallocate (grows by doubling for open-ended runs).
    :param lockstep: one row per lockstep instant; else one row per control period of
        real time, the latest state and commands.
    :param follow_commands: publish the set points of t_(k+1) once every command of t_k
        is in (lockstep with the plant in another process).
    :param from_diagnostics: fill the per-axis status columns from /diagnostics (the
        nodes run elsewhere); in-process, :meth:`record_results` fills them instead.
    """

    def __init__(self, scenario: Scenario, control_period: float, capacity: int,
                 lockstep: bool = True, follow_commands: bool = False,
                 from_diagnostics: bool = False, namespace: str = qos.NAMESPACE, **kwargs):
        """Create the publishers, subscriptions and the log."""
        super().__init__('mission', namespace=namespace, **kwargs)
        self.scenario = scenario
        self.control_period = control_period
        self.lockstep = lockstep
        self._follow_commands = follow_commands
        self._actuators = (0.0, 0.0, 0.0)
        self._first_stamp: Optional[int] = None
        self._setpoint_publishers = {
            axis: self.create_publisher(Float64, qos.SETPOINT_TOPICS[axis], qos.SETPOINT_QOS)
            for axis in AXES}
        self._published: Optional[Setpoints] = None
        self.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom,
                                 qos.STATE_QOS)
        self.create_subscription(JointState, qos.ACTUATORS_TOPIC,
                                 self._on_actuators, qos.STATE_QOS)
        for j, axis in enumerate(AXES):
            self.create_subscription(
                Float64, qos.COMMAND_TOPICS[axis],
                lambda message, j=j: self._on_command(j, message.data), qos.COMMAND_QOS)
        if from_diagnostics:
            self.create_subscription(DiagnosticArray, qos.DIAGNOSTICS_TOPIC,
                                     self._on_diagnostics, qos.DIAGNOSTICS_QOS)
        n_fields, n_axes = len(STATE_FIELDS), len(AXES)
        self._columns = {
            'time': ((), float), 'measured': ((n_fields,), float), 'odom': ((n_fields,), float),
            'setpoints': ((n_axes,), float), 'commands': ((n_axes,), float),
            'status': ((n_axes,), np.int8), 'solve_time': ((n_axes,), float),
            'active_constraints': ((n_axes,), np.int32), 'slack': ((n_axes,), float),
            'answered': ((n_axes,), bool)}
        self._log = {name: np.zeros((capacity, *shape), dtype=dtype)
                     for name, (shape, dtype) in self._columns.items()}
        self.rows = 0          # rows started (a state of a new instant was seen)
        self._row = -1
        self._odom_stamp = self._actuator_stamp = -1
        self._axis_of = {node_name(axis): j for j, axis in enumerate(AXES)}
        self.publish_setpoints(0.0)

    def publish_setpoints(self, t: float) -> None:
        """Publish the scheduled set points of time ``t`` (s) that changed since the last."""
        setpoints = self.scenario.schedule.at(t)
        for name in SETPOINT_NAMES:
            value = getattr(setpoints, name)
            if self._published is None or getattr(self._published, name) != value:
                self._setpoint_publishers[_SETPOINT_AXIS[name]].publish(Float64(data=value))
        self._published = setpoints

    def _grow(self) -> None:
        self._log = {name: np.concatenate([column, np.zeros_like(column)])
                     for name, column in self._log.items()}

    def _on_odom(self, message: Odometry) -> None:
        stamp = conversions.nanoseconds(message.header.stamp)
        if stamp == self._odom_stamp:
            return
        try:
            state = conversions.odometry_to_state(message)
        except ValueError:
            return
        self._odom_stamp = stamp
        if self._first_stamp is None:
            self._first_stamp = stamp
        elapsed = (stamp - self._first_stamp) / _NANOSECONDS
        if self.lockstep:
            self._open_row(self.rows * self.control_period)  # t_k = k Ts, as simulate()
        elif elapsed >= self.rows * self.control_period:
            self._open_row(elapsed)
        self._log['odom'][self._row] = state.to_array()
        self._complete_measured()

    def _on_actuators(self, message: JointState) -> None:
        try:
            self._actuators = conversions.actuator_values(message)
        except ValueError:
            return
        self._actuator_stamp = conversions.nanoseconds(message.header.stamp)
        self._complete_measured()

    def _open_row(self, t: float) -> None:
        if self.rows == self._log['time'].shape[0]:
            self._grow()
        self._row = self.rows
        self.rows += 1
        log = self._log
        log['time'][self._row] = t
        log['setpoints'][self._row] = [getattr(self._published, name)
                                       for name in SETPOINT_NAMES]
        log['commands'][self._row] = log['commands'][self._row - 1] if self._row else math.nan

    def _complete_measured(self) -> None:
        if self._row < 0 or (self.lockstep and self._odom_stamp != self._actuator_stamp):
            return
        values = self._log['odom'][self._row].copy()
        for name, value in zip(('rudder', 'stern_plane', 'thrust'), self._actuators):
            values[STATE_FIELDS.index(name)] = value
        self._log['measured'][self._row] = values

    def _on_command(self, j: int, value: float) -> None:
        if self._row < 0:
            return
        self._log['commands'][self._row, j] = value
        answered = self._log['answered'][self._row]
        answered[j] = True
        if self._follow_commands and answered.all():
            self.publish_setpoints((self._row + 1) * self.control_period)

    def _on_diagnostics(self, message: DiagnosticArray) -> None:
        row = self._row
        if self.lockstep:  # the stamp is the instant's
            row = round(conversions.nanoseconds(message.header.stamp) / _NANOSECONDS
                        / self.control_period)
        if not 0 <= row < self.rows:
            return
        for status in message.status:
            j = self._axis_of.get(status.name.rsplit('/', 1)[-1])
            values = {value.key: value.value for value in status.values}
            if j is None or 'status' not in values:
                continue
            log = self._log
            log['status'][row, j] = StepStatus[values['status']].value
            log['solve_time'][row, j] = float(values['solve_time_ms']) * 1e-3
            log['active_constraints'][row, j] = int(values['active_constraints'])
            log['slack'][row, j] = float(values['slack'])

    def record_results(self, row: int, results: Mapping[str, Optional[StepResult]]) -> None:
        """Store the step results (by axis) of the controllers in row ``row``."""
        if not 0 <= row < self.rows:
            return
        log = self._log
        for j, axis in enumerate(AXES):
            result = results[axis]
            if result is not None:
                log['status'][row, j] = result.status.value
                log['solve_time'][row, j] = result.solve_time
                log['active_constraints'][row, j] = result.active_constraints
                log['slack'][row, j] = result.slack

    def latest(self) -> Optional[tuple]:
        """Return (time s, measured state) of the newest row, None before the first."""
        return None if self._row < 0 else (self._log['time'][self._row],
                                           self._log['odom'][self._row])

    def complete_rows(self) -> int:
        """Count the complete rows: in lockstep, those whose three commands are all in."""
        if not self.lockstep:
            return self.rows
        answered = self._log['answered'][:self.rows].all(axis=1)
        return int(np.argmin(answered)) if not answered.all() else self.rows

    def trajectory(self, plant_name: str, plant_dt: float, wall_time: float,
                   rows: Optional[int] = None) -> Trajectory:
        """
        Return the log as a :class:`~auv_mpc_ros.core.simulation.Trajectory` of ``rows``.

        The topics carry the measured state only, so ``state`` holds it too
        (the same as the true state when the plant has no sensor noise), and
        ``final_state`` is the last measured state.
        """
        n = self.complete_rows() if rows is None else rows
        log = {name: column[:n] for name, column in self._log.items()}
        return Trajectory(
            scenario=self.scenario, plant_name=plant_name, control_period=self.control_period,
            plant_dt=plant_dt, time=log['time'], state=log['measured'],
            measured=log['measured'], setpoints=log['setpoints'], commands=log['commands'],
            status=log['status'], solve_time=log['solve_time'],
            active_constraints=log['active_constraints'], slack=log['slack'],
            final_state=self._log['measured'][n] if n < self.rows else log['measured'][-1],
            wall_time=wall_time)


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
    """Return the ``--scenario`` or the held set points (unset ones hold the start)."""
    if args.scenario is not None:
        return load_scenario(args.scenario, plant)
    start = Setpoints(**{name: float(params[PLANT_NODE][f'initial.{name}'])
                         for name in SETPOINT_NAMES})
    held = Setpoints(**{name: getattr(start, name) if getattr(args, name) is None
                        else getattr(args, name) for name in SETPOINT_NAMES})
    return held_scenario(start, held, args.duration or math.inf)


class _Run:
    """Shared state of one launcher run (either mode)."""

    def __init__(self, args: argparse.Namespace, params_file: Path):
        self.args = args
        self.params_file = params_file
        self.params = load_params(params_file)
        self.plant = args.plant or self.params[PLANT_NODE]['plant']
        self.scenario = mission_scenario(args, self.params, self.plant)
        self.period = self.params[node_name(AXES[0])]['control_period']
        duration = args.duration if args.duration is not None else self.scenario.duration
        self.steps = control_steps(duration, self.period) if math.isfinite(duration) else None
        self.duration = duration
        self._next_status = 0.0

    def done(self, mission: Mission, wall_elapsed: float) -> bool:
        if self.steps is None:
            return False
        if self.args.sim_time:
            return mission.complete_rows() >= self.steps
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
        rows = mission.complete_rows()
        if self.steps is not None:
            rows = min(rows, self.steps)
        if self.args.out is None or rows == 0:
            return
        trajectory = mission.trajectory(self.plant, self.params[PLANT_NODE]['integration_step'],
                                        wall_time, rows)
        self.args.out.mkdir(parents=True, exist_ok=True)
        write_csv(trajectory, self.args.out / 'trajectory.csv')
        plot_trajectory(trajectory, self.args.out, params_limits(self.params))
        print(f'wrote {rows} control instants to {self.args.out}', file=sys.stderr)


def _spin(run: _Run, executor: SingleThreadedExecutor, mission: Mission) -> float:
    start = time.monotonic()
    while rclpy.ok(context=mission.context) and not run.done(mission, time.monotonic() - start):
        executor.spin_once(timeout_sec=0.1)
        if not run.args.sim_time:
            mission.publish_setpoints(time.monotonic() - start)
        run.status(mission)
    run.status(mission, force=True)
    return time.monotonic() - start


def compose(context: Context, params_file: os.PathLike, scenario: Scenario,
            sim_time: bool = True, plant: Optional[str] = None,
            namespace: str = qos.NAMESPACE, capacity: int = 1024):
    """
    Put the four nodes and a :class:`Mission` on one SingleThreadedExecutor (not spun).

    In lockstep the mission publishes the set points of each instant from the
    plant's instant hook.  Returns (nodes by name incl. ``mission``, executor).
    """
    nodes = build_nodes(context, params_file, scenario, sim_time, plant, namespace)
    period = load_params(params_file)[node_name(AXES[0])]['control_period']
    mission = Mission(scenario, period, capacity, sim_time, namespace=namespace,
                      context=context)
    controllers = [nodes[node_name(axis)] for axis in AXES]

    def instant_hook(t: float) -> None:
        # At t_k the controllers' last results are those of t_(k-1).
        mission.record_results(round(t / period) - 1,
                               {c.axis: c.last_result for c in controllers})
        mission.publish_setpoints(t)

    if sim_time:
        nodes[PLANT_NODE].add_instant_hook(instant_hook)
    nodes['mission'] = mission
    executor = SingleThreadedExecutor(context=context)
    for node in nodes.values():
        executor.add_node(node)
    return nodes, executor


def close(executor: SingleThreadedExecutor, nodes: Mapping[str, Node]) -> None:
    """Shut the executor down and destroy the nodes (the composed.py teardown)."""
    executor.shutdown()
    for node in nodes.values():
        node.destroy_node()


def fly(context: Context, params_file: os.PathLike, scenario: Scenario, steps: int,
        plant: Optional[str] = None, namespace: str = qos.NAMESPACE,
        timeout: float = 120.0) -> Trajectory:
    """
    Fly ``steps`` control instants of ``scenario`` in lockstep in this process.

    The ROS counterpart of :func:`~auv_mpc_ros.core.simulation.simulate`;
    stops early (fewer rows) if ``timeout`` wall seconds pass first.
    """
    nodes, executor = compose(context, params_file, scenario, True, plant, namespace,
                              steps + 1)
    mission: Mission = nodes['mission']
    plant_node: PlantSimulator = nodes[PLANT_NODE]
    try:
        start = time.monotonic()
        while ((mission.complete_rows() < steps or plant_node.instant < steps)
               and time.monotonic() - start < timeout):
            executor.spin_once(timeout_sec=0.1)
        return mission.trajectory(plant_node.params['plant'], plant_node.plant.dt,
                                  time.monotonic() - start, min(steps, mission.complete_rows()))
    finally:
        close(executor, nodes)


def run_in_process(run: _Run, context: Context) -> float:
    """Run the four nodes and the mission on one executor here; return the wall time (s)."""
    nodes, executor = compose(context, run.params_file, run.scenario, run.args.sim_time,
                              run.plant, run.args.namespace, (run.steps or 1024) + 1)
    wall_time = 0.0
    try:
        wall_time = _spin(run, executor, nodes['mission'])
    finally:
        run.finish(nodes['mission'], wall_time)
        close(executor, nodes)
    return wall_time


def child_command(name: str, run: _Run) -> List[str]:
    """Return the command line of the child process that runs node ``name``."""
    overrides = node_overrides(run.scenario, run.args.sim_time, run.plant)[name]
    parameters = [item for p in overrides for item in ('-p', f'{p.name}:={_yaml(p.value)}')]
    return [sys.executable, '-m', *CHILD_COMMANDS[name], '--ros-args',
            '--params-file', str(run.params_file), '-r', f'__ns:={run.args.namespace}',
            *parameters]


def _yaml(value) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def stop_children(children: Sequence[subprocess.Popen]) -> None:
    """SIGINT every child, wait up to :data:`CHILD_GRACE` s, then kill what is left."""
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
                      follow_commands=run.args.sim_time, from_diagnostics=True,
                      namespace=run.args.namespace, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(mission)
    children: List[subprocess.Popen] = []
    wall_time = 0.0
    try:
        for name in CHILD_COMMANDS:
            children.append(subprocess.Popen(child_command(name, run)))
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
    context = Context()
    rclpy.init(args=argv, context=context, signal_handler_options=SignalHandlerOptions.ALL)
    try:
        (run_processes if args.processes else run_in_process)(run, context)
    except ParameterError as error:
        print(f'auv_mpc_launch: {error}', file=sys.stderr)
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())

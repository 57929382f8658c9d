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
The four nodes in closed loop: set points reached, reruns identical, equal to the headless sim.

In-process runs use one executor and lockstep sim time (:func:`launcher.fly`);
the launcher runs as a subprocess for the multi-process mode and for Ctrl-C.
"""

from dataclasses import replace
import itertools
import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import threading
import time

from auv_mpc_ros import launcher
from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.control_law import StepResult, StepStatus
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import run_scenario
from auv_mpc_ros.core.vehicle import Setpoints, STATE_FIELDS, VehicleState
from auv_mpc_ros.launcher import cli
from auv_mpc_ros.launcher.mission import Mission
from auv_mpc_ros.launcher.processes import child_command, child_params_file
from auv_mpc_ros.launcher.run import Run
from auv_mpc_ros.nodes import conversions
from auv_mpc_ros.nodes.node_process import spin_until
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from auv_mpc_ros.nodes.step_result import step_message
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
import rclpy
import rclpy.node
from std_msgs.msg import Float64MultiArray
import yaml

_namespaces = itertools.count()
START = Setpoints(speed=1.54, heading=0.0, depth=0.0)
TARGET = Setpoints(speed=1.2, heading=math.pi / 2, depth=30.0)
#: Tolerances over the last second: depth (m), heading (rad), speed (m/s).
TOLERANCE = Setpoints(speed=0.05, heading=math.radians(1.0), depth=0.5)


def namespace() -> str:
    return f'/test_loop_{os.getpid()}_{next(_namespaces)}'


def fly(scenario, steps, plant, executor_kind='single'):
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        return launcher.fly(context, default_params_file(), scenario, steps, plant,
                            namespace(), executor_kind=executor_kind)
    finally:
        rclpy.shutdown(context=context)


def assert_reached(trajectory, target: Setpoints, tolerance: Setpoints):
    last = trajectory.time >= trajectory.time[-1] - 1.0
    state = dict(zip(STATE_FIELDS, trajectory.state[last].T))
    assert np.abs(state['down'] - target.depth).max() < tolerance.depth
    heading_error = np.angle(np.exp(1j * (state['yaw'] - target.heading)))
    assert np.abs(heading_error).max() < tolerance.heading
    assert np.abs(state['u'] - target.speed).max() < tolerance.speed


def assert_equal_to_headless(trajectory, headless):
    # The headless run gets its measurements through the same quaternion round trip as
    # the ROS controllers (through_odometry), so the two must agree bit for bit.
    np.testing.assert_array_equal(trajectory.time, headless.time)
    np.testing.assert_array_equal(trajectory.setpoints, headless.setpoints)
    for name in ('state', 'measured', 'commands', 'status'):
        np.testing.assert_array_equal(getattr(trajectory, name), getattr(headless, name),
                                      err_msg=name)


@pytest.mark.parametrize('plant, duration', [('linear', 60.0), ('remus100', 120.0)])
def test_closed_loop_reaches_the_setpoints_like_the_headless_sim(plant, duration):
    scenario = launcher.held_scenario(START, TARGET, duration)
    steps = round(duration / 0.2)
    trajectory = fly(scenario, steps, plant)
    assert trajectory.n_steps == steps
    assert_reached(trajectory, TARGET, TOLERANCE)
    assert_equal_to_headless(trajectory, run_scenario(scenario, plant, through_odometry=True))


def test_reruns_are_identical_and_schedules_match_the_headless_sim():
    scenario = load_scenario('paper-heading-sine', 'linear')  # a set point every instant
    steps = round(scenario.duration / 0.2)
    first, second = fly(scenario, steps, 'linear'), fly(scenario, steps, 'linear')
    assert first.same_as(second)
    assert_equal_to_headless(first, run_scenario(scenario, 'linear', through_odometry=True))


def test_the_events_executor_flies_the_same_trajectory():
    scenario = load_scenario('survey', 'remus100')
    single = fly(scenario, 100, 'remus100')
    assert single.same_as(fly(scenario, 100, 'remus100', executor_kind='events'))


def test_in_a_current_the_speed_is_measured_through_the_water_like_headless(tmp_path):
    # The speed set point is through the water: the launcher's metrics must see the
    # plant's current as the headless simulator does, not report the speed over ground.
    sections = yaml.safe_load(Path(default_params_file()).read_text())
    plant = sections['/**/plant_simulator']['ros__parameters']
    plant['current'].update(speed=0.3, direction=math.pi / 2)
    params_file = tmp_path / 'current.yaml'
    params_file.write_text(yaml.safe_dump(sections))
    scenario = launcher.held_scenario(START, START, 20.0)
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        flown = launcher.fly(context, params_file, scenario, 100, 'remus100', namespace())
    finally:
        rclpy.shutdown(context=context)
    headless = run_scenario(scenario, 'remus100', params=load_params(params_file),
                            through_odometry=True)
    assert_equal_to_headless(flown, headless)
    np.testing.assert_allclose(flown.current, [0.0, 0.3, 0.0], atol=1e-12)
    np.testing.assert_array_equal(flown.output('speed'), headless.output('speed'))


def launch(*arguments, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, '-m', 'auv_mpc_ros.launcher', '--namespace', namespace(),
         *arguments], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


def read_csv(path: Path) -> dict:
    table = np.genfromtxt(path, delimiter=',', names=True)
    return {name: table[name] for name in table.dtype.names}


def test_processes_over_dds_reach_a_depth_setpoint(tmp_path):
    process = launch('--processes', '--plant', 'linear', '--depth', '10', '--duration', '40',
                     '--out', str(tmp_path), '--quiet')
    _, err = process.communicate(timeout=120)
    assert process.returncode == 0, err
    assert 'Traceback' not in err
    assert 'unknown parameter' not in err  # the children's params file names declared ones
    table = read_csv(tmp_path / 'trajectory.csv')
    assert table['time'].shape == (200,)
    # Nothing lost across processes: every row has its state and its three step results
    # (the first rows' results were lost when the step topics were volatile and the last
    # row's came after the run ended).
    for name, column in table.items():
        if not name.startswith('setpoint'):
            assert np.isfinite(column).all(), (name, np.flatnonzero(~np.isfinite(column)))
    assert abs(table['down'][-1] - 10.0) < 0.1, err
    assert (tmp_path / 'depth.png').is_file()
    assert (tmp_path / 'metrics.json').is_file()


def children_of(pid: int) -> list:
    path = Path(f'/proc/{pid}/task/{pid}/children')
    return [int(child) for child in path.read_text().split()] if path.exists() else []


def alive(pid: int) -> bool:
    try:
        status = Path(f'/proc/{pid}/status').read_text()
    except FileNotFoundError:
        return False
    return '\nState:\tZ' not in status


@pytest.mark.parametrize('mode, stop', [(['--processes'], signal.SIGINT),
                                        ([], signal.SIGTERM)])
def test_launcher_shuts_down_cleanly_on_a_signal(tmp_path, mode, stop):
    process = launch(*mode, '--plant', 'linear', '--depth', '5', '--real-time',
                     '--out', str(tmp_path))
    chunks = []

    def read():
        for chunk in iter(lambda: os.read(process.stderr.fileno(), 4096), b''):
            chunks.append(chunk.decode(errors='replace'))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    children = []
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and process.poll() is None:
            children = children_of(process.pid)
            # Running: the status line shows a state received over the topics.
            if '| depth' in ''.join(chunks) and len(children) == len(mode) * 4:
                break
            time.sleep(0.1)
        assert process.poll() is None, ''.join(chunks)
        assert len(children) == len(mode) * 4
        time.sleep(2.0)  # a few control periods of real time to log
        process.send_signal(stop)
        returncode = process.wait(timeout=60)
    finally:
        process.kill()
        reader.join(timeout=10)
    assert returncode == 0, ''.join(chunks)
    assert not [child for child in children if alive(child)]
    assert 'Traceback' not in ''.join(chunks), ''.join(chunks)
    assert (tmp_path / 'trajectory.csv').is_file()


def test_the_children_stop_when_the_launcher_is_killed(tmp_path):
    process = launch('--processes', '--plant', 'linear', '--depth', '5', '--real-time',
                     '--out', str(tmp_path), '--quiet')
    children = []
    try:
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and len(children) < 4 and process.poll() is None:
            children = children_of(process.pid)
            time.sleep(0.1)
        assert len(children) == 4, process.poll()
    finally:
        process.kill()  # SIGKILL: the launcher cannot stop its children itself
        process.communicate(timeout=60)
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and any(alive(child) for child in children):
        time.sleep(0.1)
    left = [child for child in children if alive(child)]
    for child in left:
        os.kill(child, signal.SIGKILL)
    assert not left


class StderrWatch:
    """Collect a process's stderr in a thread; wait (bounded) for a text to appear."""

    def __init__(self, process: subprocess.Popen):
        self.text = ''
        self._changed = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(process,), daemon=True)
        self._thread.start()

    def _read(self, process) -> None:
        for chunk in iter(lambda: os.read(process.stderr.fileno(), 4096), b''):
            with self._changed:
                self.text += chunk.decode(errors='replace')
                self._changed.notify_all()

    def wait_for(self, text: str, timeout: float = 60.0) -> bool:
        with self._changed:
            return self._changed.wait_for(lambda: text in self.text, timeout)

    def join(self) -> str:
        self._thread.join(timeout=30)
        return self.text


def test_a_setpoint_from_another_publisher_is_flown_shown_and_logged(tmp_path):
    name = namespace()
    process = subprocess.Popen(
        [sys.executable, '-m', 'auv_mpc_ros.launcher', '--namespace', name, '--plant', 'linear',
         '--depth', '5', '--real-time', '--out', str(tmp_path)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    watch = StderrWatch(process)
    try:
        # The status line shows the set point the depth controller flies with.
        assert watch.wait_for('/   5.00 m'), watch.text
        cli = subprocess.run(
            [sys.executable, '-m', 'auv_mpc_ros.setpoint_cli', 'depth', '8', '--namespace', name],
            capture_output=True, text=True, timeout=60)
        assert cli.returncode == 0, cli.stderr
        assert watch.wait_for('/   8.00 m'), watch.text  # seen from another shell
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=60) == 0
    finally:
        process.kill()
    err = watch.join()
    assert 'Traceback' not in err, err
    table = read_csv(tmp_path / 'trajectory.csv')
    logged = table['setpoint_depth'][np.isfinite(table['setpoint_depth'])]
    assert logged[0] == 5.0 and logged[-1] == 8.0, err


def test_processes_give_the_launcher_overrides_precedence(tmp_path):
    # A /**/plant_simulator section after /** outranks a -p; the children's own params file
    # must not let it (the child logged "remus100 plant" while metrics.json said linear).
    user = tmp_path / 'user.yaml'
    user.write_text('/**:\n  ros__parameters: {control_period: 0.2}\n'
                    '/**/plant_simulator:\n  ros__parameters: {plant: remus100, seed: 7}\n')
    name = namespace()
    args = cli.parse_args(['--processes', '--plant', 'linear', '--depth', '5',
                           '--params-file', str(user), '--namespace', name, '--duration', '1'])
    run = Run(args, user)
    params_file = child_params_file(run, tmp_path)
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        command = child_command(PLANT_NODE, run, params_file)
        node = rclpy.node.Node(PLANT_NODE, context=context, namespace=name,
                               cli_args=command[command.index('--ros-args'):],
                               automatically_declare_parameters_from_overrides=True)
        try:
            assert node.get_parameter('plant').value == 'linear'
            assert node.get_parameter('lockstep').value is True
            assert node.get_parameter('seed').value == 7  # the user's own value is kept
            assert node.get_parameter('initial.depth').value == 0.0
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_results_go_on_the_step_topics_and_diagnostics_at_about_1_hz():
    context = rclpy.context.Context()
    rclpy.init(context=context)
    name = namespace()
    scenario = launcher.held_scenario(START, TARGET, 20.0)
    try:
        nodes, executor = launcher.compose(context, default_params_file(), scenario, True,
                                           'linear', name, 101)
        counter = rclpy.node.Node('counter', namespace=name, context=context)
        steps, statuses = {axis: [] for axis in ('speed', 'steering', 'depth')}, []
        for axis, axis_steps in steps.items():
            counter.create_subscription(Float64MultiArray, f'step/{axis}', axis_steps.append,
                                        1000)
        counter.create_subscription(DiagnosticArray, '/diagnostics', lambda m: statuses.extend(
            s for s in m.status if s.name.startswith(name)), 1000)
        executor.add_node(counter)
        nodes['counter'] = counter
        try:
            wall = time.monotonic()
            assert spin_until(executor, lambda: nodes['mission'].complete >= 100, 120.0)
            wall = time.monotonic() - wall
            # Each controller's step of instant 101 comes after all its earlier ones (one
            # reliable publisher each): a repeated instant below 100 would be in by then.
            assert spin_until(executor, lambda: all(
                any(round(m.data[0] / 0.2) >= 101 for m in axis_steps)
                for axis_steps in steps.values()), 60.0)
        finally:
            launcher.close(executor, nodes)
    finally:
        rclpy.shutdown(context=context)
    # One per axis and instant, each instant once (the plant went on after row 100).
    for axis_steps in steps.values():
        assert [round(m.data[0] / 0.2) for m in axis_steps][:101] == list(range(101))
        assert all(len(m.data) == 7 for m in axis_steps)
    # Three controllers at about 1 Hz of wall time (and one at each change of level).
    assert len(statuses) <= 3 * (wall + 1.5) + 9, (len(statuses), wall)


def test_a_row_opens_with_the_setpoint_a_controller_reported_flying():
    # In real time a row opens on the odometry and its step results come after: the set
    # point flown from another publisher (8 m, the mission sent 5 m) must show in the new
    # row, whatever the phase of the controllers' timers (the status line showed 5 m).
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        scenario = launcher.held_scenario(START, replace(START, depth=5.0), 10.0)
        mission = Mission(scenario, 0.2, 8, lockstep=False, from_topics=True,
                          namespace=namespace(), context=context)
        try:
            for k in range(3):
                stamp = conversions.time_message(k * 200_000_000)
                mission._on_odom(conversions.state_to_odometry(VehicleState(), stamp))
                mission._on_actuators(conversions.actuators_message(VehicleState(), stamp))
                if k == 0:
                    mission._on_step(2, step_message(0, StepResult(0.0, StepStatus.CONSTRAINED),
                                                     8.0))
            assert mission.rows == 3
            assert mission.latest()[2].tolist() == [START.speed, START.heading, 8.0]
        finally:
            mission.destroy_node()
    finally:
        rclpy.shutdown(context=context)

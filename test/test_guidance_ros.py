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

"""The guidance node: in lockstep equal to the headless mission, paths in, bad input out."""

import itertools
import json
import math
import os
import subprocess
import sys

from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.mission import load_mission
from auv_mpc_ros.core.survey import run_mission, write_mission
from auv_mpc_ros.launcher.survey_lockstep import fly_survey
import numpy as np
import pytest
import rclpy

_namespaces = itertools.count()
MISSION = 'north,east,depth,speed\n0,0,10,1.54\n60,0,14,1.3\n60,-60,14,1.3\n'


def namespace() -> str:
    return f'/test_guidance_{os.getpid()}_{next(_namespaces)}'


@pytest.fixture
def mission_file(tmp_path):
    path = tmp_path / 'corner.csv'
    path.write_text(MISSION)
    return path


def test_a_lockstep_mission_equals_the_headless_run(mission_file):
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        ros = fly_survey(context, default_params_file(), mission_file, 'remus100',
                         duration=60.0, namespace=namespace())
    finally:
        rclpy.shutdown(context=context)
    headless = run_mission(load_mission(mission_file), 'remus100', load_params(),
                           duration=60.0, through_odometry=True)
    assert ros.trajectory.n_steps == headless.trajectory.n_steps == 300
    for name in ('setpoints', 'state', 'measured', 'commands', 'status'):
        np.testing.assert_array_equal(getattr(ros.trajectory, name),
                                      getattr(headless.trajectory, name), err_msg=name)
    for name in ('leg_index', 'along_track', 'cross_track', 'crab'):
        np.testing.assert_array_equal(getattr(ros, name), getattr(headless, name),
                                      err_msg=name)
    assert ros.leg_index.max() == 1  # it turned the corner
    assert math.isclose(ros.trajectory.setpoint('speed')[-1], 1.3)


def launch(*arguments, timeout=300):
    process = subprocess.run(
        [sys.executable, '-m', 'auv_mpc_ros.launcher', '--namespace', namespace(), '--quiet',
         *arguments], capture_output=True, text=True, timeout=timeout)
    assert 'Traceback' not in process.stderr, process.stderr
    return process


def test_auv_mpc_launch_flies_a_mission_with_the_headless_outputs(mission_file, tmp_path):
    out = tmp_path / 'ros'
    process = launch('--mission', str(mission_file), '--duration', '40', '--plant', 'remus100',
                     '--out', str(out))
    assert process.returncode == 0, process.stderr
    for name in ('trajectory.csv', 'guidance.csv', 'track.png', 'depth_profile.png',
                 'depth.png'):
        assert (out / name).is_file(), name
    report = json.loads((out / 'metrics.json').read_text())
    assert [leg['leg'] for leg in report['mission']['legs']] == [0, 1]
    headless = run_mission(load_mission(mission_file), 'remus100', load_params(),
                           duration=40.0, through_odometry=True)
    write_mission(headless, tmp_path / 'headless', load_params(), plots=False)
    other = tmp_path / 'headless'
    assert (out / 'guidance.csv').read_text() == (other / 'guidance.csv').read_text()
    ros_table, headless_table = (np.genfromtxt(folder / 'trajectory.csv', delimiter=',',
                                               names=True) for folder in (out, other))
    for name in ros_table.dtype.names:
        if not name.startswith('solve_time'):  # wall-clock figures
            np.testing.assert_array_equal(ros_table[name], headless_table[name], err_msg=name)


def test_auv_mpc_launch_flies_a_mission_across_processes(mission_file, tmp_path):
    process = launch('--mission', str(mission_file), '--duration', '30', '--processes',
                     '--out', str(tmp_path))
    assert process.returncode == 0, process.stderr
    table = np.genfromtxt(tmp_path / 'trajectory.csv', delimiter=',', names=True)
    received = np.isfinite(table['north'])  # best effort across processes (see launcher)
    assert received.sum() > 30, process.stderr
    assert table['north'][received][-1] > 30.0  # it flew up the first leg
    # The guidance's depth ramp (10 m -> 14 m) reached the controllers across processes (a
    # row whose controller statuses the log missed keeps the start set point).
    assert 12.0 < table['setpoint_depth'][received].max() <= 14.0


@pytest.mark.parametrize('arguments, message', [
    (['--mission', 'no_such_mission.yaml'], 'not found'),
    (['--mission', 'lawnmower.yaml', '--depth', '5'], 'no --scenario or held set points'),
    (['--mission', 'DEEP'], 'depth 150.0 m outside'),
])
def test_auv_mpc_launch_rejects_bad_missions_in_one_line(tmp_path, arguments, message):
    deep = tmp_path / 'deep.csv'
    deep.write_text('north,east,depth,speed\n0,0,10,1.5\n100,0,150,1.5\n')
    process = launch(*[str(deep) if item == 'DEEP' else item for item in arguments],
                     timeout=120)
    assert process.returncode == 2, process.stderr
    errors = [line for line in process.stderr.splitlines() if 'error' in line]
    assert len(errors) == 1 and message in errors[0], process.stderr

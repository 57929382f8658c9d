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
import math
import os

from auv_mpc_ros.core.config import default_params_file, load_params
from auv_mpc_ros.core.mission import load_mission
from auv_mpc_ros.core.survey import run_mission
from auv_mpc_ros.launcher.guided import fly_mission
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
        ros = fly_mission(context, default_params_file(), mission_file, 'remus100',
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

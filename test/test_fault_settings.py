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

"""Bad fault settings: refused by set_parameters or check_change, or exit 1 from a params file."""

import os
import subprocess
import sys

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.controller_params import check_change
from auv_mpc_ros.nodes.plant_simulator import speed_model_params
import pytest
from rclpy.parameter import Parameter
import yaml


@pytest.mark.parametrize('name, value, reason', [
    ('failsafe.command', 0.3, 'failsafe.command'),          # outside the input limits
    ('failsafe.command', 2.0, ''),                          # outside the descriptor range
    ('failsafe.command', -1, ''),                           # int for a double
    ('failsafe.stale_periods', 0.5, ''),                    # below one period
    ('envelope.depth_hysteresis', 6.0, 'envelope.depth_hysteresis'),  # >= the margin
    ('envelope.abort_pitch', 0.3, 'limits.pitch_max'),      # inside the MPC's pitch limit
    ('limits.input_max', -0.15, 'failsafe.command'),        # would exclude the failsafe
])
def test_set_parameters_refuses_bad_fault_settings(ros, name, value, reason):
    node = ros.add(ControllerNode('depth', namespace=ros.ns, context=ros.context))
    before = node.get_parameter(name).value
    result = node.set_parameters([Parameter(name, value=value)])[0]
    assert not result.successful and result.reason
    assert reason in result.reason
    assert node.get_parameter(name).value == before and node.params[name] == before


@pytest.mark.parametrize('section, parameters, named', [
    ('depth_controller', {'failsafe': {'command': 5.0}}, 'failsafe.command'),
    ('depth_controller', {'envelope': {'depth_hysteresis': 9.0}}, 'envelope.depth_hysteresis'),
    ('speed_controller', {'failsafe': {'stale_periods': 'three'}}, 'failsafe.stale_periods'),
])
def test_invalid_fault_settings_in_a_params_file_exit_1_with_one_line(
        tmp_path, section, parameters, named):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({f'/**/{section}': {'ros__parameters': parameters}}))
    process = subprocess.run(
        [sys.executable, '-m', 'auv_mpc_ros.nodes.controller_node', section.split('_')[0],
         '--ros-args', '--params-file', str(path), '-r', f'__ns:=/test_fault_{os.getpid()}'],
        capture_output=True, text=True, timeout=60)
    assert process.returncode == 1
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and named in lines[0], process.stderr


def test_the_plant_process_takes_its_speed_model_from_the_params_file(tmp_path):
    path = tmp_path / 'heavy.yaml'
    path.write_text(yaml.safe_dump({'/**/speed_controller': {'ros__parameters': {
        'model': {'mass': 62.82}}}}))
    args = ['plant_simulator', '--ros-args', '--params-file', str(path)]
    assert speed_model_params(args)['model.mass'] == 62.82
    assert speed_model_params(['plant_simulator'])['model.mass'] == 31.41
    broken = tmp_path / 'broken.yaml'
    broken.write_text('/**/plant_simulator: [unclosed')
    process = subprocess.run(
        [sys.executable, '-m', 'auv_mpc_ros.nodes.plant_simulator', '--ros-args',
         '--params-file', str(broken)], capture_output=True, text=True, timeout=60)
    assert process.returncode == 1
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and 'broken.yaml' in lines[0], process.stderr


def test_a_change_keeps_the_set_point_and_the_vehicle_in_force_inside_without_ros():
    params = load_params()['depth_controller']
    state = VehicleState(u=1.5, down=60.0)
    check_change('depth', params, 50.0, state)
    check_change('depth', params, None, None)  # nothing in force yet
    shallow = dict(params, **{'setpoint.max': 40.0})
    with pytest.raises(ValueError, match='the set point in force, 50.0, lies outside'):
        check_change('depth', shallow, 50.0, state)
    # 60 m deep is beyond 50 m + envelope.depth_margin (5 m).
    with pytest.raises(ValueError, match='the vehicle would be outside the new envelope'):
        check_change('depth', dict(params, **{'setpoint.max': 50.0}), 45.0, state)
    with pytest.raises(ValueError, match='failsafe.command'):
        check_change('depth', dict(params, **{'failsafe.command': 5.0}), None, None)

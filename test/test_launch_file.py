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
``launch/auv_mpc.launch.py``: its arguments and the four nodes it starts.

launch_ros is not on PyPI, so this test runs only where ROS 2 Jazzy is
installed (apt) or a harness provides it; the file is also checked by hand
with ``ros2 launch`` (docs/ros_interface.md says how).
"""

import importlib.util
from pathlib import Path

import pytest

launch = pytest.importorskip('launch', reason='launch (ROS 2 Jazzy) is not installed; '
                             'launch_ros is not on PyPI')
launch_ros = pytest.importorskip('launch_ros', reason='launch_ros (ROS 2 Jazzy) is not '
                                 'installed; it is not on PyPI')

LAUNCH_FILE = Path(__file__).resolve().parents[1] / 'launch' / 'auv_mpc.launch.py'


def load_description():
    spec = importlib.util.spec_from_file_location('auv_mpc_launch_file', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.generate_launch_description()


def test_the_launch_file_declares_its_arguments_and_starts_four_nodes():
    description = load_description()
    arguments = {entity.name: entity.default_value
                 for entity in description.entities
                 if isinstance(entity, launch.actions.DeclareLaunchArgument)}
    assert set(arguments) == {'plant', 'namespace', 'params_file', 'sim_time'}
    context = launch.LaunchContext()
    for entity in description.entities:
        if isinstance(entity, launch.actions.DeclareLaunchArgument):
            entity.visit(context)
    context.launch_configurations.update({'plant': 'linear', 'sim_time': 'true'})
    opaque = [e for e in description.entities if isinstance(e, launch.actions.OpaqueFunction)]
    nodes = [node for e in opaque for node in e.execute(context)]
    assert sorted(node.node_executable for node in nodes) == [
        'depth_controller', 'plant_simulator', 'speed_controller', 'steering_controller']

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
``ros2 launch auv_mpc_ros auv_mpc.launch.py``: the plant and the three MPC controllers.

Launch arguments:

- ``plant``: ``linear`` or ``remus100``; empty (default) keeps the params file's choice.
- ``namespace``: namespace of the four nodes (default ``auv``).
- ``params_file``: ROS 2 params file (default: the installed ``config/auv_mpc.yaml``).
- ``sim_time``: ``false`` (default) runs in real time, the controllers on their
  5 Hz timers; ``true`` runs the sim-time lockstep: the plant publishes
  ``/clock`` and waits for the three commands of each control instant.

Set points come from outside, e.g. ``ros2 run auv_mpc_ros auv_mpc_setpoint depth 10``
or ``ros2 topic pub --once /auv/setpoint/depth std_msgs/msg/Float64 "{data: 10.0}"``.
For a logged run with a mission, use ``auv_mpc_launch`` instead.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

PACKAGE = 'auv_mpc_ros'
EXECUTABLES = ('plant_simulator', 'speed_controller', 'steering_controller',
               'depth_controller')


def _nodes(context, *args, **kwargs):
    plant = LaunchConfiguration('plant').perform(context)
    sim_time = LaunchConfiguration('sim_time').perform(context).lower() in ('true', '1')
    overrides = {'lockstep': sim_time}
    nodes = []
    for executable in EXECUTABLES:
        parameters = [LaunchConfiguration('params_file'), overrides]
        if executable == 'plant_simulator' and plant:
            parameters.append({'plant': plant})
        nodes.append(Node(package=PACKAGE, executable=executable, name=executable,
                          namespace=LaunchConfiguration('namespace'),
                          parameters=parameters, output='screen'))
    return nodes


def generate_launch_description() -> LaunchDescription:
    """Return the four nodes with their launch arguments."""
    default_params = os.path.join(get_package_share_directory(PACKAGE), 'config',
                                  'auv_mpc.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('plant', default_value='',
                              description='linear or remus100 (empty: the params file)'),
        DeclareLaunchArgument('namespace', default_value='auv',
                              description='namespace of the four nodes'),
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 params file of the four nodes'),
        DeclareLaunchArgument('sim_time', default_value='false',
                              description='true: sim-time lockstep (the plant publishes '
                                          '/clock); false: real time'),
        OpaqueFunction(function=_nodes),
    ])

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
``auv_mpc_launch``: the plant, the three controllers and a mission, in one process or five.

:mod:`~auv_mpc_ros.launcher.composition` puts the nodes on one executor
(composed.py style), :mod:`~auv_mpc_ros.launcher.processes` runs them as child
processes, :mod:`~auv_mpc_ros.launcher.mission` publishes the set points and
logs the run, :mod:`~auv_mpc_ros.launcher.run` holds one run's state and
output, and :mod:`~auv_mpc_ros.launcher.cli` is the command line.
"""

from auv_mpc_ros.launcher.cli import main
from auv_mpc_ros.launcher.composition import close, compose, EXECUTORS, fly, node_overrides
from auv_mpc_ros.launcher.mission import held_scenario, Mission

__all__ = ['close', 'compose', 'EXECUTORS', 'fly', 'held_scenario', 'main', 'Mission',
           'node_overrides']

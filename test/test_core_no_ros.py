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

"""The numerical core imports and runs with every ROS module made unimportable."""

from pathlib import Path
import subprocess
import sys

import auv_mpc_ros.core

CORE = Path(auv_mpc_ros.core.__file__).parent
ROS_MODULES = ('rclpy', 'rosidl_runtime_py', 'std_msgs', 'nav_msgs', 'geometry_msgs',
               'rosgraph_msgs', 'diagnostic_msgs', 'ament_index_python', 'rcl_interfaces',
               'builtin_interfaces')

SCRIPT = """
import importlib, importlib.abc, pkgutil, sys

class BlockRos(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {blocked!r}:
            raise ImportError('ROS is blocked in this test: ' + name)
        return None

sys.meta_path.insert(0, BlockRos())
import auv_mpc_ros.core as core
names = sorted(m.name for m in pkgutil.iter_modules(core.__path__))
for name in names:
    importlib.import_module('auv_mpc_ros.core.' + name)
from auv_mpc_ros.core.autopilot import Autopilot
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.vehicle import Setpoints, VehicleState
commands, _ = Autopilot.from_params(load_params()).step(VehicleState(u=1.5), Setpoints(1.5, 0, 5))
assert not any(m.split('.')[0] in {blocked!r} for m in sys.modules)
print(len(names), 'core modules imported without ROS')
"""


def test_core_never_imports_ros():
    modules = sorted(p.stem for p in CORE.glob('*.py') if p.stem != '__init__')
    assert {'models', 'design', 'controller', 'autopilot'} <= set(modules)
    result = subprocess.run(
        [sys.executable, '-c', SCRIPT.format(blocked=set(ROS_MODULES))],
        capture_output=True, text=True, timeout=120, cwd=CORE.parents[1])
    assert result.returncode == 0, result.stderr
    assert f'{len(modules)} core modules imported without ROS' in result.stdout

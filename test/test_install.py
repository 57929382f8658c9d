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
``ros2 run`` finds every executable: after the pip install and after a colcon build.

``ros2 run PKG EXE`` resolves ``<prefix>/lib/PKG/EXE`` through the ament index
(``ament_index_python.get_package_prefix``); these tests do that resolution.
"""

from importlib import metadata
import os
from pathlib import Path
import shutil
import subprocess
import sys

from ament_index_python.packages import get_package_prefix, get_package_share_directory
import pytest

PACKAGE = 'auv_mpc_ros'
SOURCE = Path(__file__).resolve().parents[1]
#: Every console script the package declares (setup.py's EXECUTABLES).
EXECUTABLES = sorted(entry.name for entry in metadata.distribution(PACKAGE).entry_points
                     if entry.group == 'console_scripts')
RESOLVE = """
import os, sys
from ament_index_python.packages import get_package_prefix
prefix = get_package_prefix(sys.argv[1])
for name in sys.argv[2:]:
    path = os.path.join(prefix, 'lib', sys.argv[1], name)
    assert os.access(path, os.X_OK), path
print(prefix)
"""


def test_the_installed_package_declares_the_node_executables():
    assert {'plant_simulator', 'speed_controller', 'steering_controller', 'depth_controller',
            'auv_mpc_launch', 'auv_mpc_setpoint'} <= set(EXECUTABLES)


def test_pip_install_lets_ros2_run_resolve_every_executable(tmp_path):
    prefix = Path(get_package_prefix(PACKAGE))  # AMENT_PREFIX_PATH holds sys.prefix
    for name in EXECUTABLES:
        assert os.access(prefix / 'lib' / PACKAGE / name, os.X_OK), name
    share = Path(get_package_share_directory(PACKAGE))
    assert (share / 'config' / 'auv_mpc.yaml').is_file()
    # The shim runs the installed module (from a directory without the source tree), in
    # the activated environment (its shebang is `/usr/bin/env python3`).
    activated = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep
                     + os.environ.get('PATH', ''))
    process = subprocess.run([str(prefix / 'lib' / PACKAGE / 'auv_mpc_setpoint'), 'depth', '-5'],
                             capture_output=True, text=True, cwd=tmp_path, env=activated,
                             timeout=60)
    assert process.returncode == 1 and 'outside' in process.stderr, process.stderr


@pytest.mark.skipif(shutil.which('colcon', path=os.path.dirname(sys.executable)) is None,
                    reason='colcon is not installed next to this Python')
def test_colcon_build_installs_every_executable_in_the_ament_layout(tmp_path):
    source = tmp_path / 'src' / PACKAGE
    shutil.copytree(SOURCE, source, ignore=shutil.ignore_patterns(
        '.*', 'build', 'install', 'log', 'runs', 'docs', '__pycache__', '*.egg-info'))
    environment = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep
                       + os.environ.get('PATH', ''))
    build = subprocess.run(
        [os.path.join(os.path.dirname(sys.executable), 'colcon'), 'build',
         '--base-paths', 'src', '--event-handlers', 'console_direct-'],
        cwd=tmp_path, env=environment, capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stdout + build.stderr
    install = tmp_path / 'install' / PACKAGE
    # Nothing is written into the source tree (it once got build/ros2_run).
    assert not (source / 'build').exists() and not list(source.glob('*.egg-info'))
    for name in EXECUTABLES:
        assert os.access(install / 'lib' / PACKAGE / name, os.X_OK), name
    assert (install / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / PACKAGE).is_file()
    assert (install / 'share' / PACKAGE / 'config' / 'auv_mpc.yaml').is_file()
    resolved = subprocess.run(
        [sys.executable, '-c', RESOLVE, PACKAGE, *EXECUTABLES], capture_output=True,
        text=True, timeout=60, env=dict(environment, AMENT_PREFIX_PATH=str(install)))
    assert resolved.returncode == 0, resolved.stderr
    assert Path(resolved.stdout.strip()) == install

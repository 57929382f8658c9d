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
The plants' kernels built ahead of time fly bit for bit as numba's JIT, without numba.

One build of the extension (numba.pycc, ~5 s of CPU) into a copy of the package.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

SOURCE = Path(__file__).resolve().parents[1]

#: Flies both plants (thrust and rpm propulsion, a current) and prints a digest of it all.
_FLY = """
import hashlib, sys
from auv_mpc_ros.core import kernels
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.remus100 import linearise, Remus100Plant
from auv_mpc_ros.core.simulation import run_scenario
from auv_mpc_ros.core.vehicle_file import load_vehicle
digest = hashlib.sha256()
params = load_params()
params['plant_simulator'].update({'current.speed': 0.3, 'current.direction': 1.0})
for plant, vehicle, duration in (('remus100', 'remus100', 60.0), ('linear', 'remus100', 20.0),
                                 ('remus100', 'remus100-nomunk', 30.0)):
    params['plant_simulator']['vehicle'] = vehicle
    trajectory = run_scenario('survey', plant, params, duration=duration)
    for name in ('state', 'measured', 'commands'):
        digest.update(getattr(trajectory, name).tobytes())
for model in linearise(Remus100Plant(parameters=load_vehicle('remus100-nomunk').parameters),
                       1.2).values():
    digest.update(model.A.tobytes() + model.B.tobytes())
print(kernels.COMPILED_BY.split(':')[0], 'numba' in sys.modules, digest.hexdigest(), sep='|')
"""


@pytest.fixture(scope='module')
def package(tmp_path_factory):
    """Return a copy of the package and its config with the extension built in it."""
    if shutil.which('cc') is None and shutil.which('gcc') is None:
        pytest.skip('no C compiler to build the extension with')
    root = tmp_path_factory.mktemp('aot')
    for folder in ('auv_mpc_ros', 'config'):
        shutil.copytree(SOURCE / folder, root / folder,
                        ignore=shutil.ignore_patterns('__pycache__', '_kernels_*'))
    build = subprocess.run([sys.executable, '-m', 'auv_mpc_ros.core.kernels',
                            str(root / 'auv_mpc_ros' / 'core')], cwd=root,
                           capture_output=True, text=True, timeout=600)
    assert build.returncode == 0, build.stderr
    return root


def _fly(root: Path, **environment) -> list:
    process = subprocess.run([sys.executable, '-c', _FLY], cwd=root, capture_output=True,
                             text=True, timeout=600,
                             env={**os.environ, 'PYTHONPATH': str(root), **environment})
    assert process.returncode == 0, process.stderr
    return process.stdout.strip().split('|')


def test_the_extension_flies_bit_for_bit_as_the_jit_and_never_imports_numba(package):
    ahead, numba_ahead, digest_ahead = _fly(package)
    jit, numba_jit, digest_jit = _fly(package, AUV_MPC_ROS_JIT='1')
    assert (ahead, numba_ahead) == ('ahead of time', 'False')
    assert (jit, numba_jit) == ('numba jit', 'True')
    assert digest_ahead == digest_jit


def test_an_extension_built_from_other_source_is_never_loaded(package, tmp_path):
    stale = tmp_path / 'stale'
    shutil.copytree(package, stale)
    dynamics = stale / 'auv_mpc_ros' / 'core' / 'remus100_dynamics.py'
    dynamics.write_text(dynamics.read_text() + '\n# an edit after the build\n')
    compiled_by, numba_imported, _ = _fly(stale)
    assert (compiled_by, numba_imported) == ('numba jit', 'True')

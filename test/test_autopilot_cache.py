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

"""The autopilot cache returns the very build or nothing: a bad entry never changes a run."""

import copy
import csv
import hashlib
import os
import pickle
import subprocess
import sys

from auv_mpc_ros.core import autopilot_cache
from auv_mpc_ros.core.autopilot import Autopilot, match_plant
from auv_mpc_ros.core.autopilot_cache import cache_key, cached_autopilot, MAX_ENTRIES
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.scenarios import load_scenario
from auv_mpc_ros.core.simulation import simulate
from auv_mpc_ros.core.vehicle_file import vehicle_path
import numpy as np
import pytest

DURATION = 20.0  # s of the survey: its first heading and depth changes


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / 'cache'
    monkeypatch.setenv('AUV_MPC_ROS_CACHE', str(folder))
    return folder


@pytest.fixture(scope='module')
def matched():
    return match_plant(load_params(), 'remus100')


def _fly(params, autopilot):
    plant = make_plant(params['plant_simulator'], params['speed_controller'])
    return simulate(plant, autopilot, load_scenario('survey', 'remus100'), duration=DURATION)


def _same_flight(first, second):
    return all(np.array_equal(getattr(first, name), getattr(second, name))
               for name in ('state', 'measured', 'commands', 'status', 'active_constraints',
                            'slack'))


@pytest.fixture(scope='module')
def fresh(matched):
    return _fly(matched, Autopilot.from_params(matched))


def _entry(folder):
    entries = list(folder.glob('*.autopilot'))
    assert len(entries) == 1, entries
    return entries[0]


def _no_build(monkeypatch):
    def refuse(params):
        raise AssertionError('built instead of loaded from the cache')
    monkeypatch.setattr(Autopilot, 'from_params', refuse)


def test_a_hit_is_loaded_not_built_and_flies_bit_for_bit_as_a_fresh_build(
        cache, matched, fresh, monkeypatch):
    first = cached_autopilot(matched)  # a miss: built and stored
    assert _same_flight(_fly(matched, first), fresh)
    _no_build(monkeypatch)
    loaded = cached_autopilot(matched)
    assert loaded is not first
    model = loaded.controllers['depth'].controller.model
    assert not model.A.flags.writeable  # frozen as built
    assert _same_flight(_fly(matched, loaded), fresh)


@pytest.mark.parametrize('damage', ['garbage', 'truncated', 'flipped bit', 'not an autopilot'])
def test_a_corrupt_or_foreign_entry_is_rebuilt_never_loaded(damage, cache, matched, fresh,
                                                            monkeypatch):
    cached_autopilot(matched)
    entry = _entry(cache)
    data = entry.read_bytes()
    header = len(autopilot_cache._MAGIC) + 65
    if damage == 'garbage':
        entry.write_bytes(b'\x00' * 100)
    elif damage == 'truncated':
        entry.write_bytes(data[:len(data) // 2])
    elif damage == 'flipped bit':
        flipped = bytearray(data)
        flipped[header + len(data[header:]) // 2] ^= 0x01
        entry.write_bytes(bytes(flipped))
    else:  # a consistent entry (right digest) of something else
        payload = pickle.dumps({'not': 'an autopilot'})
        entry.write_bytes(autopilot_cache._MAGIC + hashlib.sha256(payload).hexdigest().encode()
                          + b'\n' + payload)
    rebuilt = cached_autopilot(matched)
    assert _same_flight(_fly(matched, rebuilt), fresh)
    _no_build(monkeypatch)  # and the entry was written anew
    assert _same_flight(_fly(matched, cached_autopilot(matched)), fresh)


def test_the_key_changes_with_the_params_the_files_they_name_and_the_code(
        matched, tmp_path, monkeypatch):
    key = cache_key(matched)
    assert cache_key(copy.deepcopy(matched)) == key  # a key of the content, not the object
    weights = copy.deepcopy(matched)
    weights['depth_controller']['mpc.output_weight'] *= 1.0 + 1e-15
    assert cache_key(weights) != key
    vehicle = tmp_path / 'remus_copy.yaml'
    vehicle.write_text(vehicle_path('remus100').read_text())
    named = copy.deepcopy(matched)
    for node in ('steering_controller', 'depth_controller'):
        named[node]['model.vehicle'] = str(vehicle)
    named_key = cache_key(named)
    assert named_key != key
    vehicle.write_text(vehicle_path('remus100').read_text() + '\n# an edit\n')
    assert cache_key(named) != named_key  # the same name, other bytes
    source = tmp_path / 'package'
    source.mkdir()
    (source / 'design.py').write_text('GAIN = 1\n')
    monkeypatch.setattr(autopilot_cache, '_PACKAGE', source)
    code_key = cache_key(matched)
    (source / 'design.py').write_text('GAIN = 2\n')
    assert cache_key(matched) != code_key
    monkeypatch.setattr(autopilot_cache, '_library_versions', lambda: {'numpy': 'other'})
    assert cache_key(matched) != code_key


def test_off_or_unwritable_the_cache_only_builds(tmp_path, matched, fresh, monkeypatch):
    monkeypatch.setenv('AUV_MPC_ROS_CACHE', 'off')
    assert _same_flight(_fly(matched, cached_autopilot(matched)), fresh)
    blocker = tmp_path / 'a_file'
    blocker.write_text('')
    monkeypatch.setenv('AUV_MPC_ROS_CACHE', str(blocker / 'cache'))  # under a file: unwritable
    assert _same_flight(_fly(matched, cached_autopilot(matched)), fresh)
    assert list(tmp_path.iterdir()) == [blocker]


def test_only_the_newest_entries_are_kept(cache, matched, monkeypatch):
    monkeypatch.setattr(autopilot_cache, 'MAX_ENTRIES', 2)
    variants = []
    for index in range(3):
        variant = copy.deepcopy(matched)
        variant['speed_controller']['mpc.output_weight'] += index
        variants.append(variant)
        cached_autopilot(variant)
    kept = {path.name for path in cache.glob('*.autopilot')}
    assert kept == {cache_key(variant) + '.autopilot' for variant in variants[1:]}
    assert MAX_ENTRIES >= 2


def test_auv_mpc_sim_runs_the_same_from_a_cold_and_a_warm_cache(tmp_path):
    command = [sys.executable, '-m', 'auv_mpc_ros.sim_cli', '--scenario', 'paper-depth',
               '--plant', 'remus100', '--duration', '10', '--no-plots']
    environment = {'AUV_MPC_ROS_CACHE': str(tmp_path / 'cache')}
    trajectories = []
    for run in ('cold', 'warm'):
        out = tmp_path / run
        process = subprocess.run(command + ['--out', str(out)], capture_output=True, text=True,
                                 timeout=300, env={**os.environ, **environment})
        assert process.returncode == 0, process.stderr
        with open(out / 'trajectory.csv') as stream:
            rows = list(csv.DictReader(stream))
        trajectories.append([{name: value for name, value in row.items()
                              if not name.startswith('solve_time')} for row in rows])
        assert len(list((tmp_path / 'cache').glob('*.autopilot'))) == 1
    assert trajectories[0] == trajectories[1]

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

"""Campaigns: spec, reproducible runs, failed runs as rows, Dask local vs by hand, resume."""

import os
from pathlib import Path
import subprocess
import sys
import time

from auv_mpc_ros.campaign.cli import main, run_campaign
from auv_mpc_ros.campaign.results import (
    comparable, nearest_rank, RESULTS_FILE, ResultsTable, summarise)
from auv_mpc_ros.campaign.runs import fly, make_context, STATUS_ERROR, STATUS_OK
from auv_mpc_ros.campaign.spec import load_spec, spec_from_dict
import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
#: Wall-time limits of the hand-started cluster (generous: the machine may be loaded).
START_DEADLINE = 120.0

SPEC = {
    'name': 'test', 'seed': 11, 'runs_per_cell': 4,
    'scenarios': ['paper-heading-step'], 'plants': ['remus100'],
    'contenders': {'discrete-mpc': {},
                   'classical': {'controllers': {'controller.kind': 'classical'}}},
    'perturbations': {
        # One draw in three is an invalid vehicle: that run must be a row with its error.
        'hydrodynamic_scale': {'choice': [0.9, 1.1, -1.0]},
        'current.speed': {'uniform': [0.0, 0.2]},
        'current.direction': {'uniform': [0.0, 6.283185307179586]},
        'seed': {'integers': [0, 1000]},
        'noise.angle_std': 0.001,
        'initial.heading': {'uniform': [-0.1, 0.1]},
    },
}


def test_runs_are_reproducible_from_spec_and_index_and_paired_across_contenders():
    spec, again = spec_from_dict(SPEC), spec_from_dict(dict(SPEC))
    assert spec.n_runs == 8 and spec.fingerprint == again.fingerprint
    assert [spec.run(i) for i in range(8)] == [again.run(i) for i in range(8)]
    # Run i and i + 4 are replicate i of the two contenders: the same perturbed vehicle.
    for i in range(4):
        assert spec.run(i).contender == 'discrete-mpc' and spec.run(i + 4).contender == 'classical'
        assert spec.run(i).perturbations == spec.run(i + 4).perturbations
    assert len({spec.run(i).perturbations['current.speed'] for i in range(4)}) == 4
    # Adding a perturbation leaves the draws of the others unchanged.
    perturbations = {**SPEC['perturbations'], 'net_buoyancy': {'normal': [0, 2]}}
    more = spec_from_dict({**SPEC, 'perturbations': perturbations})
    assert more.run(2).perturbations['seed'] == spec.run(2).perturbations['seed']
    with pytest.raises(ValueError, match='run index'):
        spec.run(8)


def test_grids_expand_into_contenders():
    spec = spec_from_dict({**SPEC, 'contenders': {'base': {}}, 'grids': {'w': {
        'overlay': {'controllers': {'mpc.form': 'discrete'}},
        'axes': {'depth_controller.mpc.input_rate_weight': [5.0, 20.0],
                 'depth_controller.mpc.laguerre_pole': [0.3, 0.5]}}}})
    assert len(spec.contenders) == 5
    overlay = spec.contenders['w[input_rate_weight=5.0,laguerre_pole=0.5]']
    assert overlay['depth_controller'] == {'mpc.input_rate_weight': 5.0,
                                           'mpc.laguerre_pole': 0.5}
    assert overlay['controllers'] == {'mpc.form': 'discrete'}


@pytest.mark.parametrize('change, message', [
    ({'scenarios': ['nowhere']}, 'unknown scenarios'),
    ({'perturbations': {'warp_factor': 1.0}}, 'warp_factor'),
    ({'perturbations': {'net_buoyancy': {'uniform': [2.0, 1.0]}}}, 'low <= high'),
    ({'perturbations': {'net_buoyancy': {'poisson': [1.0]}}}, 'poisson'),
    ({'contenders': {'x': {'depth_controler': {}}}}, 'depth_controler'),
    ({'runs_per_cell': 0}, 'runs_per_cell'),
    ({'colour': 'red'}, 'colour'),
])
def test_bad_specs_are_named(change, message):
    with pytest.raises(ValueError, match=message):
        spec_from_dict({**SPEC, **change})


def test_a_run_that_raises_is_a_row_with_its_error():
    spec = spec_from_dict(SPEC)
    context = make_context(spec)
    bad = next(i for i in range(spec.n_runs)
               if spec.run(i).perturbations['hydrodynamic_scale'] < 0.0)
    row = fly(context, spec.run(bad))
    assert row['status'] == STATUS_ERROR and 'hydrodynamic_scale' in row['error']
    assert row['index'] == bad and 'depth.iae' not in row and row['wall_time'] >= 0.0
    good = next(i for i in range(spec.n_runs)
                if spec.run(i).perturbations['hydrodynamic_scale'] > 0.0)
    row = fly(context, spec.run(good))
    assert row['status'] == STATUS_OK and row['steering.settling_time'] is not None
    assert len(row['trace.heading']) == 60  # one sample a second over 60 s


def test_reused_autopilot_flies_a_run_as_a_fresh_one_does():
    spec = spec_from_dict(SPEC)
    fresh = fly(make_context(spec), spec.run(5))
    context = make_context(spec)
    for index in (4, 6, 7):  # the same worker flew other runs of the cell before
        fly(context, spec.run(index))
    reused = fly(context, spec.run(5))
    for name in ('steering.iae', 'depth.iae', 'speed.iae', 'trace.heading'):
        assert reused[name] == fresh[name]


def test_summary_statistics_are_nearest_rank_and_never_is_worst():
    assert nearest_rank([3.0, 1.0, 2.0, 4.0], 50.0) == 2.0
    assert nearest_rank(list(range(1, 101)), 95.0) == 95
    rows = [{'scenario': 's', 'plant': 'p', 'contender': 'c', 'status': STATUS_OK,
             'depth.step_size': 30.0, 'depth.settling_time': t} for t in (50.0, 60.0, None)]
    rows.append({'scenario': 's', 'plant': 'p', 'contender': 'c', 'status': STATUS_ERROR})
    stats = summarise(rows)[('s', 'p')]['c']
    assert stats['runs'] == 4 and stats['failed'] == 0.25
    assert stats['depth.settling_time'] == (60.0, np.inf, np.inf)
    assert stats['depth.settling_time.never'] == pytest.approx(1.0 / 3.0)


def _write_spec(folder: Path) -> Path:
    path = folder / 'spec.yaml'
    path.write_text(yaml.safe_dump(SPEC))
    return path


def _wait_for(predicate, what: str, deadline: float = START_DEADLINE) -> None:
    end = time.monotonic() + deadline
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f'timed out waiting for {what}')
        time.sleep(0.1)


@pytest.fixture(scope='module')
def loopback_cluster(tmp_path_factory):
    """Start a Dask scheduler and two single-threaded workers by hand on 127.0.0.1."""
    folder = tmp_path_factory.mktemp('cluster')
    scheduler_file = folder / 'scheduler.json'
    env = {**os.environ, 'PYTHONPATH': str(REPO), 'OPENBLAS_NUM_THREADS': '1'}
    dask = [sys.executable, '-m', 'dask']
    processes = [subprocess.Popen(
        dask + ['scheduler', '--host', '127.0.0.1', '--port', '0', '--no-dashboard',
                '--scheduler-file', str(scheduler_file)],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        _wait_for(scheduler_file.exists, 'the scheduler file')
        for _ in range(2):
            processes.append(subprocess.Popen(
                dask + ['worker', '--scheduler-file', str(scheduler_file), '--host',
                        '127.0.0.1', '--nthreads', '1', '--no-dashboard'],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        client = Client(scheduler_file=str(scheduler_file), timeout=START_DEADLINE)
        client.wait_for_workers(2, timeout=START_DEADLINE)
        assert all(info['host'] == '127.0.0.1'
                   for info in client.scheduler_info()['workers'].values())
        yield client
        client.close()
    finally:
        for process in processes:
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()


def test_hand_started_cluster_gives_the_local_table_run_by_run_and_resume_loses_nothing(
        loopback_cluster, tmp_path):
    spec_path = _write_spec(tmp_path)
    address = loopback_cluster.scheduler.address
    assert address.startswith('tcp://127.0.0.1:')
    common = [str(spec_path), '--no-plots', '--progress', 'never']
    assert main(common + ['--out', str(tmp_path / 'remote'), '--scheduler', address]) == 0
    assert main(common + ['--out', str(tmp_path / 'local'), '--workers', '2']) == 0
    remote = pq.read_table(tmp_path / 'remote' / RESULTS_FILE)
    local = pq.read_table(tmp_path / 'local' / RESULTS_FILE)
    assert remote.num_rows == local.num_rows == 8
    assert comparable(remote).equals(comparable(local))
    assert len(set(remote.column('worker').to_pylist())) == 2  # both workers flew runs
    statuses = remote.column('status').to_pylist()
    assert STATUS_ERROR in statuses and STATUS_OK in statuses
    assert (tmp_path / 'remote' / 'summary.md').read_text().count('| runs |') == 1

    # Interrupt after three runs: they are in the table; the rerun flies only the rest.
    spec = load_spec(spec_path)
    folder = tmp_path / 'resumed'

    def interrupt(row, seen=[]):
        seen.append(row)
        if len(seen) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_campaign(spec, folder, loopback_cluster, on_row=interrupt)
    kept = pq.read_table(folder / RESULTS_FILE).to_pylist()
    assert len(kept) == 3
    assert main(common + ['--out', str(folder), '--scheduler', address, '--resume']) == 0
    resumed = pq.read_table(folder / RESULTS_FILE)
    assert comparable(resumed).equals(comparable(remote))
    after = {row['index']: row for row in resumed.to_pylist()}
    for row in kept:  # not flown again: the same timing as before the interruption
        assert after[row['index']]['wall_time'] == row['wall_time']
    assert len(ResultsTable(folder, spec).finished) == 8


def test_a_folder_of_another_spec_is_refused_and_a_bad_scheduler_is_one_line(tmp_path, capsys):
    spec_path = _write_spec(tmp_path)
    other = tmp_path / 'other.yaml'
    other.write_text(yaml.safe_dump({**SPEC, 'seed': 12}))
    folder = tmp_path / 'out'
    table = ResultsTable(folder, load_spec(spec_path))
    table.write()
    assert main([str(other), '--out', str(folder), '--no-plots']) == 2
    assert 'holds another campaign' in capsys.readouterr().err
    assert main([str(spec_path), '--out', str(tmp_path / 'x'), '--resume']) == 2
    assert 'no results' in capsys.readouterr().err
    assert main([str(tmp_path / 'missing.yaml')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'missing.yaml' in err

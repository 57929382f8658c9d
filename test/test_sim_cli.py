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

import csv
import json
import math
from pathlib import Path
import subprocess
import sys

from auv_mpc_ros.core.autopilot import AXES
from auv_mpc_ros.core.plotting import csv_header
from auv_mpc_ros.core.run_files import write_json
from auv_mpc_ros.sim_cli import main
import pytest

PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def test_run_writes_csv_figures_and_metrics(tmp_path, capsys):
    out = tmp_path / 'depth'
    assert main(['--scenario', 'paper-depth', '--plant', 'linear', '--duration', '20',
                 '--out', str(out), '--progress', 'always']) == 0
    captured = capsys.readouterr()
    assert 'paper-depth on linear' in captured.out and 'settle 2% s' in captured.out
    assert captured.err.endswith('100%\n')
    for axis in AXES:
        assert (out / f'{axis}.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    with open(out / 'trajectory.csv') as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == csv_header() and len(rows) == 1 + 100
    assert float(rows[-1][0]) == pytest.approx(19.8)
    report = json.loads((out / 'metrics.json').read_text())
    assert report['scenario'] == 'paper-depth' and report['plant'] == 'linear'
    assert report['duration'] == pytest.approx(20.0)
    assert report['exercised_axes'] == ['depth']
    assert report['metrics']['depth']['step_size'] == 100.0
    assert report['metrics']['depth']['settling_time'] is None
    assert set(report['controller']) == set(AXES)


def test_custom_schedule(tmp_path, capsys):
    schedule = tmp_path / 'leg.csv'
    schedule.write_text('time,speed,heading,depth\n0,1.54,0.5,2\n')
    out = tmp_path / 'leg'
    assert main(['--schedule', str(schedule), '--plant', 'linear', '--duration', '10',
                 '--out', str(out), '--no-plots']) == 0
    report = json.loads((out / 'metrics.json').read_text())
    assert report['scenario'] == 'leg'
    assert report['exercised_axes'] == ['steering', 'depth']
    assert report['metrics']['steering']['settling_time'] <= 8.0
    assert not list(out.glob('*.png'))


def test_list(capsys):
    assert main(['--list']) == 0
    listing = capsys.readouterr().out
    for name in ('paper-depth', 'paper-heading-step', 'paper-heading-sine', 'paper-speed',
                 'survey'):
        assert name in listing
    assert 'remus100 300 s' in listing


@pytest.mark.parametrize('argv, message', [
    (['--scenario', 'paper-dpeth'], "unknown scenario 'paper-dpeth'"),
    (['--scenario', 'survey', '--plant', 'steamship'], "unknown plant 'steamship'"),
    (['--scenario', 'survey', '--duration', '0.3'], 'not a whole number of control periods'),
    (['--schedule', 'missing.csv'], 'does not exist'),
    ([], 'give --scenario NAME'),
])
def test_bad_input_is_one_clear_line(argv, message, capsys, tmp_path):
    assert main(argv + ['--out', str(tmp_path / 'x')]) == 2
    err = capsys.readouterr().err
    assert err.startswith('auv_mpc_sim: error: ') and message in err
    assert err.count('\n') == 1
    assert not (tmp_path / 'x').exists()


def test_process_exit_code_on_a_bad_scenario():
    result = subprocess.run(
        [sys.executable, '-m', 'auv_mpc_ros.sim_cli', '--scenario', 'nope'],
        cwd=PACKAGE_ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert result.stderr.strip().startswith("auv_mpc_sim: error: unknown scenario 'nope'")


def test_a_diverging_loop_is_reported(tmp_path, capsys):
    params = tmp_path / 'params.yaml'
    text = (PACKAGE_ROOT / 'config' / 'auv_mpc.yaml').read_text()
    # Without the pitch limit and the set-point governor the depth MPC noses the vehicle
    # past 89 deg in the 100 m dive.
    params.write_text(text.replace('pitch_max: 0.349', 'pitch_max: 3.0')
                      .replace('error_max: 4.0', 'error_max: 0.0'))
    assert main(['--scenario', 'paper-depth', '--plant', 'remus100', '--params-file',
                 str(params), '--out', str(tmp_path / 'x')]) == 1
    err = capsys.readouterr().err
    assert err.startswith('auv_mpc_sim: error: the closed loop diverged: ')


def _refuse(token):
    raise ValueError(f'bare {token} in JSON')


def test_metrics_json_is_strict_json(tmp_path):
    write_json(tmp_path / 'm.json', {'a': math.nan, 'b': [1.0, math.inf], 'c': {'d': -math.inf}})
    assert json.loads((tmp_path / 'm.json').read_text(), parse_constant=_refuse) == {
        'a': None, 'b': [1.0, None], 'c': {'d': None}}
    out = tmp_path / 'run'
    assert main(['--scenario', 'paper-speed', '--plant', 'linear', '--duration', '10',
                 '--out', str(out), '--no-plots']) == 0
    json.loads((out / 'metrics.json').read_text(), parse_constant=_refuse)


def _raise(error):
    def run():
        raise error
    return run


def test_run_command_turns_a_user_error_into_one_line_and_a_status(capsys):
    from auv_mpc_ros.core.plant_base import PlantDivergedError
    from auv_mpc_ros.entry_points import INTERRUPTED, run_command
    from auv_mpc_ros.sim_cli import ERRORS
    assert run_command('prog', lambda: 0) == 0
    assert run_command('prog', _raise(ValueError('bad\n  value'))) == 2
    assert capsys.readouterr().err == 'prog: error: bad value\n'
    assert run_command('prog', _raise(PlantDivergedError('pitch 89 deg')), ERRORS) == 1
    assert capsys.readouterr().err == 'prog: error: the closed loop diverged: pitch 89 deg\n'
    assert run_command('prog', _raise(MemoryError()), ERRORS) == 2
    assert 'out of memory' in capsys.readouterr().err
    assert run_command('prog', _raise(KeyboardInterrupt())) == INTERRUPTED
    with pytest.raises(TypeError):  # a bug is not a user error: it keeps its traceback
        run_command('prog', _raise(TypeError('a bug')))

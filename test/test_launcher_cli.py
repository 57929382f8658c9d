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
Error paths of the command-line programs: one line and a non-zero exit, never a traceback.

Bad set points, namespaces, output folders, params files and durations are
refused before anything runs; a Ctrl-C while a program is still loading, and
one that stops a ``--processes`` run while its children load, end quietly.
"""

import itertools
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from auv_mpc_ros import design_cli, setpoint_cli, sim_cli
from auv_mpc_ros.entry_points import INTERRUPTED
from auv_mpc_ros.launcher import cli
from auv_mpc_ros.launcher.run import PREALLOCATED_ROWS, Run
import pytest

_namespaces = itertools.count()
BIN = Path(sys.executable).parent
PARTIAL = ('/**/depth_controller:\n  ros__parameters:\n'
           '    mpc: {input_rate_wieght: 3.0, output_weight: 2.0}\n')


def namespace() -> str:
    return f'/test_cli_{os.getpid()}_{next(_namespaces)}'


def one_error_line(err: str, program: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f'{program}: error: '), err
    assert 'Traceback' not in err
    return lines[0]


@pytest.mark.parametrize('argv, message', [
    (['--plant', 'linear', '--depth', '500', '--duration', '2'], 'depth 500 is outside [0, 100]'),
    (['--speed', '-1', '--duration', '2'], 'speed -1 is outside [0, 2.5]'),
    (['--namespace', 'bad ns!', '--duration', '1'], "invalid namespace 'bad ns!'"),
    (['--params-file', 'missing.yaml'], 'No such file'),
])
def test_the_launcher_refuses_bad_input_before_it_starts(argv, message, capsys):
    assert cli.main(argv) == 2
    assert message in one_error_line(capsys.readouterr().err, 'auv_mpc_launch')


def test_the_launcher_checks_out_before_it_runs(tmp_path, capsys):
    blocker = tmp_path / 'a_file'
    blocker.write_text('')
    started = time.monotonic()
    assert cli.main(['--plant', 'linear', '--duration', '600', '--out',
                     str(blocker / 'run')]) == 2
    line = one_error_line(capsys.readouterr().err, 'auv_mpc_launch')
    assert '--out' in line and 'cannot write' in line
    assert time.monotonic() - started < 60.0  # refused, not flown for 600 s first


def test_a_list_params_file_is_one_line(tmp_path, capsys):
    path = tmp_path / 'list.yaml'
    path.write_text('- a\n- b\n')
    assert cli.main(['--params-file', str(path)]) == 2
    assert 'expected a map' in one_error_line(capsys.readouterr().err, 'auv_mpc_launch')


def test_a_huge_duration_preallocates_a_bounded_log():
    args = cli.parse_args(['--duration', '1e9', '--plant', 'linear'])
    run = Run(args, args.params_file or cli.default_params_file())
    assert run.steps == 5_000_000_000 and run.capacity == PREALLOCATED_ROWS + 1


def test_a_partial_params_file_flies_and_warns_of_a_misspelt_key(tmp_path):
    params = tmp_path / 'partial.yaml'
    params.write_text(PARTIAL)
    process = subprocess.run(
        [sys.executable, '-m', 'auv_mpc_ros.launcher', '--params-file', str(params),
         '--plant', 'linear', '--depth', '2', '--duration', '1', '--quiet',
         '--namespace', namespace(), '--out', str(tmp_path / 'run')],
        capture_output=True, text=True, timeout=120)
    assert process.returncode == 0, process.stderr
    assert 'Traceback' not in process.stderr
    warnings = [line for line in process.stderr.splitlines() if 'input_rate_wieght' in line]
    assert len(warnings) == 1 and "did you mean 'mpc.input_rate_weight'" in warnings[0]
    assert (tmp_path / 'run' / 'trajectory.csv').is_file()


def test_sim_refuses_a_duration_it_cannot_log(tmp_path, capsys):
    assert sim_cli.main(['--scenario', 'survey', '--duration', '1e12',
                         '--out', str(tmp_path / 'x')]) == 2
    assert 'control instants needs' in one_error_line(capsys.readouterr().err, 'auv_mpc_sim')


def test_sim_refuses_a_schedule_above_the_surface(tmp_path, capsys):
    schedule = tmp_path / 'up.csv'
    schedule.write_text('time,speed,heading,depth\n0,1.54,0,5\n10,1.54,0,-50\n')
    assert sim_cli.main(['--schedule', str(schedule), '--plant', 'linear',
                         '--out', str(tmp_path / 'x')]) == 2
    line = one_error_line(capsys.readouterr().err, 'auv_mpc_sim')
    assert 'depth -50 is outside [0, 100]' in line and 'up.csv' in line
    assert not (tmp_path / 'x').exists()


def test_partial_params_files_apply_over_the_defaults(tmp_path, capsys, caplog):
    params = tmp_path / 'partial.yaml'
    params.write_text(PARTIAL)
    assert sim_cli.main(['--scenario', 'paper-depth', '--plant', 'linear', '--duration', '2',
                         '--params-file', str(params), '--out', str(tmp_path / 'x'),
                         '--no-plots']) == 0
    assert design_cli.main(['--params-file', str(params), '--json']) == 0
    assert 'plant_simulator' not in capsys.readouterr().err
    assert "did you mean 'mpc.input_rate_weight'" in caplog.text


def test_the_setpoint_cli_refuses_a_bad_namespace(capsys):
    assert setpoint_cli.main(['depth', '5', '--namespace', 'bad ns!']) == 1
    err = capsys.readouterr().err.strip()
    assert err.count('\n') == 0 and "invalid namespace 'bad ns!'" in err


@pytest.mark.parametrize('program', ['auv_mpc_launch', 'auv_mpc_sim', 'depth_controller'])
def test_a_ctrl_c_while_loading_exits_quietly(program):
    executable = BIN / program
    if not executable.exists():
        pytest.skip(f'{executable} is not installed (run .ci/venv.sh)')
    # -X importtime reports each module as its import completes: once auv_mpc_ros.core is
    # in, the entry point is loading the program's own (slow) modules: the SIGINT lands there.
    process = subprocess.Popen([str(executable)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True,
                               env=dict(os.environ, PYTHONPROFILEIMPORTTIME='1'))
    try:
        lines = []
        for line in process.stderr:
            lines.append(line)
            if line.rstrip().endswith('auv_mpc_ros.core'):
                break
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        process.kill()
    err = ''.join(lines) + err
    assert 'auv_mpc_ros.core' in err
    assert 'Traceback' not in err and 'KeyboardInterrupt' not in err, err
    assert process.returncode in (INTERRUPTED, 0), err


def test_a_ctrl_c_while_the_children_load_leaves_no_traceback(tmp_path):
    process = subprocess.Popen(
        [sys.executable, '-m', 'auv_mpc_ros.launcher', '--processes', '--plant', 'linear',
         '--depth', '2', '--duration', '600', '--quiet', '--namespace', namespace()],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        children = Path(f'/proc/{process.pid}/task/{process.pid}/children')
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and len(children.read_text().split()) < 4:
            time.sleep(0.01)
        process.send_signal(signal.SIGINT)  # the four children are starting up
        _, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 0, err
    assert 'Traceback' not in err and 'KeyboardInterrupt' not in err, err

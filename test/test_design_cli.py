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

"""The design report and its CLI, ``auv_mpc_design``."""

import json

from auv_mpc_ros.core.autopilot import AXES, controller_from_params, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.report import design_report
from auv_mpc_ros.design_cli import main
import numpy as np


def test_report_holds_the_gains_and_eigenvalues_the_controllers_use():
    params = load_params()
    report = design_report(params)
    assert list(report) == list(AXES)
    for axis in AXES:
        design = controller_from_params(axis, params[node_name(axis)]).design
        entry = report[axis]['discrete']
        np.testing.assert_allclose(entry['K_mpc'], design.K_mpc[0])
        assert entry['stable'] and report[axis]['continuous']['stable']
        assert entry['spectral_radius'] < 1.0
        assert report[axis]['continuous']['max_real_part'] < 0.0
    depth_open_loop = np.array(report['depth']['model']['open_loop_eigenvalues'])
    assert depth_open_loop[:, 0].max() > 0.39  # the unstable Munk-moment pair


def test_cli_prints_k_mpc_and_eigenvalues_for_all_three_axes(capsys):
    assert main([]) == 0
    text = capsys.readouterr().out
    for axis in AXES:
        assert f'== {axis}' in text
    assert text.count('K_mpc = [') == 6
    assert 'UNSTABLE' not in text


def test_cli_json_round_trips(capsys):
    assert main(['--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['depth']['discrete']['horizon'] == 50


def test_cli_reports_a_bad_params_file_in_one_line(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('depth_controller: [1, 2]\n')
    assert main(['--params-file', str(bad)]) == 2
    error = capsys.readouterr().err
    assert error.startswith('auv_mpc_design: error:') and 'ros__parameters' in error
    assert main(['--params-file', str(tmp_path / 'missing.yaml')]) == 2

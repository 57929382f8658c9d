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

"""Headless missions on remus100: ALOS against plain LOS in a current, the set-point timing."""

import json
import math

from auv_mpc_ros import sim_cli
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.guidance import crab_equilibrium, LosLaw, Waypoint
from auv_mpc_ros.core.guide import guidance_settings
from auv_mpc_ros.core.mission import Mission
from auv_mpc_ros.core.survey import run_mission
import numpy as np
import pytest

SPEED = 1.54
#: One 260 m line north at 20 m, flown in a 0.3 m/s current towards the east (across it).
LINE = Mission('line', (Waypoint(0.0, 0.0, 20.0, SPEED), Waypoint(260.0, 0.0, 20.0, SPEED)))


def params_with_current(speed=0.3, direction=math.pi / 2):
    params = load_params()
    params['plant_simulator'].update({'current.speed': speed, 'current.direction': direction})
    return params


@pytest.fixture(scope='module')
def flown():
    params = params_with_current()
    return {law: run_mission(LINE, 'remus100', params, law=law) for law in LosLaw}


def test_alos_removes_the_offset_plain_los_keeps_in_a_cross_current(flown):
    lookahead = guidance_settings(load_params()).lookahead
    beta = crab_equilibrium(0.3, SPEED)
    adaptive, plain = flown[LosLaw.ALOS], flown[LosLaw.LOS]
    late = adaptive.trajectory.time > 120.0
    assert np.abs(adaptive.cross_track[late]).max() < 0.2
    assert adaptive.crab[-1] == pytest.approx(beta, rel=0.2)
    assert plain.crab.max() == 0.0
    # Plain LOS: the analytic offset Delta tan(beta) of a vehicle crabbing through the water.
    assert plain.cross_track[late].mean() == pytest.approx(lookahead * math.tan(beta), rel=0.2)
    assert adaptive.complete and plain.complete


def test_the_guidance_set_points_are_flown_one_period_later(flown):
    run = flown[LosLaw.ALOS]
    headings = run.trajectory.setpoint('steering')
    # Row 0 flies the start set points; row k the guidance output of k - 1 (as in ROS).
    assert headings[0] == 0.0
    crab, cross = run.crab, run.cross_track
    expected = -crab[:-1] - np.arctan(cross[:-1] / guidance_settings(load_params()).lookahead)
    np.testing.assert_allclose(headings[1:], expected, atol=1e-12)


def test_per_leg_metrics_go_into_the_report(flown):
    report = flown[LosLaw.ALOS].report()
    leg, = report['legs']
    assert leg['line'] and leg['completed'] and not leg['loop']
    assert leg['length'] == 260.0 and 250.0 < leg['path_length'] < 270.0
    assert leg['cross_track_rms'] < 0.2
    assert report['law'] == 'alos' and report['lines']['lines_completed'] == 1


def test_auv_mpc_sim_flies_a_mission_file(tmp_path, capsys):
    mission = tmp_path / 'short.csv'
    mission.write_text('north,east,depth,speed\n0,0,5,1.54\n120,0,8,1.54\n120,60,8,1.54\n')
    out = tmp_path / 'out'
    assert sim_cli.main(['--mission', str(mission), '--out', str(out), '--law', 'los',
                         '--progress', 'never']) == 0
    for name in ('trajectory.csv', 'guidance.csv', 'track.png', 'depth_profile.png',
                 'steering.png', 'metrics.json'):
        assert (out / name).is_file(), name
    report = json.loads((out / 'metrics.json').read_text())
    assert report['mission']['law'] == 'los' and len(report['mission']['legs']) == 2
    assert 'metrics' in report
    assert 'mission short (los)' in capsys.readouterr().out


@pytest.mark.parametrize('arguments, message', [
    (['--mission', 'no_such.yaml'], 'not found'),
    (['--mission', 'lawnmower.yaml', '--duration', '0.3'], 'whole number'),
])
def test_auv_mpc_sim_rejects_bad_missions_in_one_line(tmp_path, capsys, arguments, message):
    assert sim_cli.main(arguments + ['--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and 'Traceback' not in err and len(err.strip().splitlines()) == 1


def test_a_dive_angle_above_the_pitch_limit_is_refused():
    params = load_params()
    params['guidance']['dive_angle'] = 0.4
    with pytest.raises(ValueError, match='pitch_max'):
        guidance_settings(params)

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

"""Mission files, the lawnmower generator, geodetic waypoints and the per-leg metrics."""

import math

from auv_mpc_ros.core.config import default_params_file
from auv_mpc_ros.core.guidance import build_legs, Waypoint
from auv_mpc_ros.core.leg_metrics import leg_metrics, line_summary
from auv_mpc_ros.core.mission import (find_mission_file, lawnmower, load_mission,
                                      local_from_geodetic, Mission)
import numpy as np
import pytest

SHIPPED = default_params_file().parent / 'missions' / 'lawnmower.yaml'


def test_lawnmower_lines_alternate_and_step_to_starboard():
    mission = lawnmower((10.0, 5.0), 0.0, 200.0, 50.0, 4, 20.0, 1.54)
    points = [(w.north, w.east) for w in mission.waypoints]
    assert points == [(10.0, 5.0), (210.0, 5.0), (210.0, 55.0), (10.0, 55.0),
                      (10.0, 105.0), (210.0, 105.0), (210.0, 155.0), (10.0, 155.0)]
    assert mission.lines == (0, 2, 4, 6)
    assert all(w.depth == 20.0 and w.speed == 1.54 for w in mission.waypoints)
    legs = build_legs(mission.waypoints, 0.26)
    assert [round(leg.length, 9) for leg in legs] == [200.0, 50.0] * 3 + [200.0]


def test_lawnmower_heading_east_steps_south_and_negative_spacing_to_port():
    east = lawnmower((0.0, 0.0), math.pi / 2, 100.0, 20.0, 2, 5.0, 1.0)
    assert east.waypoints[2].north == pytest.approx(-20.0)
    assert east.waypoints[1].east == pytest.approx(100.0)
    port = lawnmower((0.0, 0.0), 0.0, 100.0, -20.0, 2, 5.0, 1.0)
    assert port.waypoints[2].east == pytest.approx(-20.0)


@pytest.mark.parametrize('change', [{'lines': 0}, {'lines': 2.0}, {'line_length': math.nan},
                                    {'line_spacing': 0.0}, {'depth': math.inf}])
def test_lawnmower_rejects_bad_arguments(change):
    arguments = {'origin': (0.0, 0.0), 'heading': 0.0, 'line_length': 200.0,
                 'line_spacing': 50.0, 'lines': 4, 'depth': 20.0, 'speed': 1.54}
    arguments.update(change)
    with pytest.raises(ValueError):
        lawnmower(**arguments)


def test_the_shipped_lawnmower_is_the_bench_survey():
    mission = load_mission(SHIPPED)
    assert mission.waypoints == lawnmower((0.0, 0.0), 0.0, 200.0, 50.0, 4, 20.0, 1.54).waypoints
    assert mission.lines == (0, 2, 4, 6)
    assert find_mission_file('lawnmower.yaml') == SHIPPED


def test_geodetic_offsets_match_the_length_of_a_degree():
    # At 45 deg: 1 deg of latitude is 111131.8 m, 1 deg of longitude 78846.8 m (WGS-84).
    north, east = local_from_geodetic(45.001, 7.001, 45.0, 7.0)
    assert north == pytest.approx(111.1318, rel=1e-4)
    assert east == pytest.approx(78.8468, rel=1e-4)
    assert local_from_geodetic(0.0, -179.999, 0.0, 179.999)[1] == pytest.approx(
        0.002 * math.pi / 180.0 * 6378137.0)
    with pytest.raises(ValueError):
        local_from_geodetic(91.0, 0.0, 0.0, 0.0)


def test_yaml_waypoints_with_an_origin_and_defaults(tmp_path):
    path = tmp_path / 'survey.yaml'
    path.write_text('name: box\norigin: {latitude: 45.0, longitude: 7.0}\nspeed: 1.2\n'
                    'depth: 10.0\nwaypoints:\n  - {latitude: 45.0, longitude: 7.0}\n'
                    '  - {latitude: 45.001, longitude: 7.0, depth: 15.0}\n'
                    '  - {north: 111.0, east: 80.0, speed: 1.5}\n')
    mission = load_mission(path)
    assert mission.name == 'box' and mission.lines == (0, 1)
    assert mission.waypoints[0] == Waypoint(0.0, 0.0, 10.0, 1.2)
    assert mission.waypoints[1].north == pytest.approx(111.1318, rel=1e-4)
    assert mission.waypoints[1].depth == 15.0
    assert mission.waypoints[2] == Waypoint(111.0, 80.0, 10.0, 1.5)


def test_csv_waypoints_local_and_geodetic(tmp_path):
    local = tmp_path / 'local.csv'
    local.write_text('# a comment\nnorth,east,depth,speed\n0,0,5,1.5\n100,0,10,1.5\n')
    assert load_mission(local).waypoints[1] == Waypoint(100.0, 0.0, 10.0, 1.5)
    geodetic = tmp_path / 'geodetic.csv'
    geodetic.write_text('latitude,longitude,depth,speed\n45.0,7.0,5,1.5\n45.0,7.001,5,1.5\n')
    waypoints = load_mission(geodetic).waypoints
    assert waypoints[0] == Waypoint(0.0, 0.0, 5.0, 1.5)  # the first row is the origin
    assert waypoints[1].east == pytest.approx(78.8468, rel=1e-4)


@pytest.mark.parametrize('name, text, message', [
    ('a.yaml', 'waypoints:\n  - {north: 0, east: 0, depth: 5, speed: 1}\n', 'at least two'),
    ('b.yaml', 'waypoints:\n  - {north: 0, east: 0, depth: 5, speed: 1}\n'
               '  - {north: 0, east: 0, depth: 5, speed: 1}\n', 'duplicates'),
    ('c.yaml', 'waypoints: []\nwrong: 1\n', 'unknown keys'),
    ('d.yaml', 'waypoints:\n  - {latitude: 1, longitude: 1, depth: 5, speed: 1}\n'
               '  - {latitude: 2, longitude: 1, depth: 5, speed: 1}\n', 'need an origin'),
    ('e.yaml', 'waypoints:\n  - {north: 0, east: .nan, depth: 5, speed: 1}\n', 'finite'),
    ('f.yaml', 'waypoints:\n  - {north: 0, east: 0, speed: 1}\n', 'missing'),
    ('g.yaml', 'lawnmower: {origin: [0, 0]}\n', 'missing'),
    ('h.yaml', ': [\n', 'not valid YAML'),
    ('i.csv', 'north,east,depth,speed\n0,0,5,fast\n', 'not a number'),
    ('j.csv', '', 'empty CSV'),
    ('k.txt', 'north,east\n', 'must end in'),
])
def test_bad_mission_files_name_the_file_and_the_problem(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as error:
        load_mission(path)
    assert name in str(error.value)


def test_a_missing_mission_file_lists_the_shipped_ones():
    with pytest.raises(ValueError, match='lawnmower.yaml'):
        find_mission_file('no_such_mission.yaml')


def test_mission_lines_must_be_legs():
    waypoints = (Waypoint(0.0, 0.0, 5.0, 1.0), Waypoint(10.0, 0.0, 5.0, 1.0))
    with pytest.raises(ValueError, match='line legs'):
        Mission('m', waypoints, lines=(1,))


def test_leg_metrics_of_a_synthetic_track():
    legs = build_legs([Waypoint(0.0, 0.0, 5.0, 1.0), Waypoint(100.0, 0.0, 5.0, 1.0),
                       Waypoint(100.0, 100.0, 5.0, 1.0)], 0.26)
    time = np.arange(200) * 1.0
    north = np.minimum(time, 100.0)
    # Leg 0: 0.5 m to starboard; leg 1 (running east) starts 3 m short of its line and
    # crosses it by 1 m within the first 30 s, then holds 0.2 m to port of it.
    east = np.full(200, 0.5)
    north[100:] = 100.0 + np.interp(time[100:], [100, 110, 130, 199], [-3.0, 1.0, -0.2, -0.2])
    east[100:] = time[100:] - 100.0
    leg_index = (time >= 100).astype(int)
    leg_index[-1] = 2  # complete
    yaw = np.where(time < 100, 0.0, math.pi / 2)
    first, second = leg_metrics(time, north, east, yaw, leg_index, legs, lines=(0, 1))
    assert first.time == 99.0 and first.cross_track_rms == pytest.approx(0.5)
    assert first.path_length == pytest.approx(99.0)
    assert second.cross_track_max == pytest.approx(0.2)
    assert second.overshoot == pytest.approx(1.0)
    assert second.completed and not second.loop and second.turn == 0.0
    summary = line_summary([first, second])
    assert summary['cross_track_max'] == pytest.approx(0.5) and summary['loops'] == 0


def test_a_full_turn_on_a_leg_is_a_loop():
    legs = build_legs([Waypoint(0.0, 0.0, 5.0, 1.0), Waypoint(100.0, 0.0, 5.0, 1.0)], 0.26)
    time = np.arange(60) * 1.0
    yaw = np.linspace(0.0, 2.0 * math.pi, 60) % (2.0 * math.pi)
    metrics, = leg_metrics(time, time, np.zeros(60), yaw, np.zeros(60, int), legs, lines=(0,))
    assert metrics.loop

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

import math

from auv_mpc_ros.core.scenarios import (
    AxisSchedule, custom_scenario, load_scenario, load_schedule_file, parse_axis_schedule,
    Scenario, scenario_from_dict, scenario_names, Schedule, Sine)
from auv_mpc_ros.core.vehicle import Setpoints
import numpy as np
import pytest

PAPER = ('paper-depth', 'paper-heading-step', 'paper-heading-sine', 'paper-speed')
START = Setpoints(speed=1.54, heading=0.0, depth=0.0)


def test_shipped_scenarios_load_for_every_plant():
    names = scenario_names()
    assert set(PAPER) | {'survey'} <= set(names)
    for name in names:
        for plant in (None, 'linear', 'remus100'):
            scenario = load_scenario(name, plant)
            assert scenario.name == name and scenario.duration > 0.0
            assert scenario.schedule.sample(np.arange(0.0, scenario.duration, 0.2)).shape[1] == 3


def test_paper_scenarios_match_table_two():
    depth = load_scenario('paper-depth', 'linear')
    assert depth.schedule.at(0.0) == Setpoints(1.54, 0.0, 100.0)
    assert depth.initial == START
    heading = load_scenario('paper-heading-step', 'linear')
    assert heading.schedule.at(0.0).heading == 1.0
    speed = load_scenario('paper-speed', 'linear')
    assert speed.initial.speed == 0.0 and speed.schedule.at(0.0).speed == 1.0
    sine = load_scenario('paper-heading-sine', 'linear')
    period = sine.schedule.heading.sine.period
    assert sine.schedule.at(period / 4.0).heading == pytest.approx(0.5)
    assert sine.schedule.at(period / 2.0).heading == pytest.approx(0.0, abs=1e-12)


def test_remus100_overrides_hold_a_depth_and_start_in_trim():
    speed = load_scenario('paper-speed', 'remus100')
    assert speed.initial == Setpoints(1.54, 0.0, 5.0)
    assert speed.schedule.at(30.0) == Setpoints(1.0, 0.0, 5.0)
    heading = load_scenario('paper-heading-step', 'remus100')
    assert heading.schedule.depth.values == (5.0,)
    assert load_scenario('paper-depth', 'remus100').duration >= 1.1 * 191.0
    sine = load_scenario('paper-heading-sine', 'remus100')
    assert sine.schedule.heading.sine.period == 40.0


def test_survey_sequence():
    survey = load_scenario('survey', 'remus100')
    assert survey.schedule.at(0.0) == Setpoints(1.54, 0.0, 30.0)
    assert survey.schedule.at(130.0).heading == pytest.approx(math.pi / 2.0)
    assert survey.schedule.at(200.0).speed == 1.0
    assert survey.schedule.last_change() == 180.0


def test_unknown_scenario_lists_the_known_ones():
    with pytest.raises(ValueError, match='unknown scenario .*paper-depth'):
        load_scenario('paper-dpeth')


def test_zero_order_hold_switches_at_the_step_time():
    schedule = AxisSchedule((0.0, 10.0), (1.0, 2.0))
    assert schedule.sample(np.array([0.0, 9.999, 10.0, 50.0])).tolist() == [1.0, 1.0, 2.0, 2.0]
    assert schedule.value(np.nextafter(10.0, 0.0)) == 2.0
    sine = AxisSchedule((0.0,), (1.0,), Sine(amplitude=2.0, period=8.0, start=4.0))
    assert sine.value(2.0) == 1.0
    assert sine.value(6.0) == pytest.approx(3.0)
    assert not sine.is_step_sequence


@pytest.mark.parametrize('times, values, message', [
    ((1.0,), (0.0,), 'first step must be at time 0'),
    ((0.0, 5.0, 5.0), (0.0, 1.0, 2.0), 'strictly increasing'),
    ((0.0, 1.0), (0.0,), 'as many step times as values'),
    ((0.0,), (math.nan,), 'finite'),
])
def test_bad_axis_schedules(times, values, message):
    with pytest.raises(ValueError, match=message):
        AxisSchedule(times, values)


def test_yaml_forms_of_an_axis():
    assert parse_axis_schedule(3.0) == AxisSchedule.constant(3.0)
    assert parse_axis_schedule([[0.0, 1.0], [5.0, 2.0]]).times == (0.0, 5.0)
    both = parse_axis_schedule({'steps': [[0.0, 1.0]],
                                'sine': {'amplitude': 1.0, 'period': 4.0}})
    assert both.value(1.0) == pytest.approx(2.0)
    for bad, message in [({'sine': {'amplitude': 1.0}}, 'missing'),
                         ({'sine': {'amplitude': 1.0, 'period': -1.0}}, 'period'),
                         ({'ramp': 1.0}, 'unknown keys'),
                         ([[0.0, 1.0, 2.0]], 'pairs'), ('fast', 'must be a number')]:
        with pytest.raises(ValueError, match=message):
            parse_axis_schedule(bad)


def test_scenario_validation():
    base = {'duration': 10.0, 'initial': {'speed': 1.0, 'heading': 0.0, 'depth': 0.0}}
    scenario = scenario_from_dict('x', base)
    assert scenario.schedule.at(3.0) == Setpoints(1.0, 0.0, 0.0)
    for change, message in [({'duration': -1.0}, 'duration'),
                            ({'initial': {'speed': 1.0}}, 'initial needs'),
                            ({'setpoints': {'pitch': 0.1}}, 'unknown keys'),
                            ({'plants': {'linear': {'seed': 1}}}, 'unknown keys'),
                            ({'colour': 'red'}, 'unknown keys')]:
        with pytest.raises(ValueError, match=message):
            scenario_from_dict('x', {**base, **change}, 'linear')
    with pytest.raises(ValueError, match='missing duration'):
        scenario_from_dict('x', {'initial': base['initial']})


def test_csv_schedule(tmp_path):
    path = tmp_path / 'mission.csv'
    path.write_text('# a survey\ntime,speed,heading,depth\n10,1.2,,20\n50,,0.5,\n')
    schedule = load_schedule_file(path, START)
    assert schedule.at(0.0) == START
    assert schedule.at(10.0) == Setpoints(1.2, 0.0, 20.0)
    assert schedule.at(60.0) == Setpoints(1.2, 0.5, 20.0)
    assert schedule.depth.times == (0.0, 10.0)
    scenario = custom_scenario(path, START)
    assert scenario.duration == pytest.approx(170.0) and scenario.name == 'mission'
    assert custom_scenario(path, START, duration=30.0).duration == 30.0


def test_yaml_schedule(tmp_path):
    path = tmp_path / 'mission.yaml'
    path.write_text('- {time: 0.0, depth: 10.0}\n- {time: 20.0, heading: -1.0}\n')
    schedule = load_schedule_file(path, START)
    assert schedule.at(25.0) == Setpoints(1.54, -1.0, 10.0)
    assert isinstance(schedule, Schedule)


@pytest.mark.parametrize('name, text, message', [
    ('m.csv', 'time,speed\n0,fast\n', 'is not a number'),
    ('m.csv', 'time,speed\n5,1\n2,1\n', 'strictly increasing'),
    ('m.csv', 'time,pitch\n0,1\n', 'unknown keys'),
    ('m.csv', '', 'empty CSV'),
    ('m.yaml', '{time: 0}\n', 'list of rows'),
    ('m.yaml', '- {speed: 1.0}\n', 'missing time'),
    ('m.yaml', '- [unclosed\n', 'not valid YAML'),
    ('m.txt', 'time\n', 'must end in'),
])
def test_bad_schedule_files(tmp_path, name, text, message):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_schedule_file(path, START)


def test_missing_schedule_file(tmp_path):
    with pytest.raises(ValueError, match='does not exist'):
        load_schedule_file(tmp_path / 'nope.csv', START)


def test_scenario_rejects_bad_duration():
    schedule = Schedule(*(AxisSchedule.constant(0.0) for _ in range(3)))
    with pytest.raises(ValueError, match='duration'):
        Scenario('x', math.inf, START, schedule)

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

"""Issue 8, the dive of a vehicle whose fins cannot hold the pitch limit, and its bound."""

from functools import lru_cache
import math

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.dive_bound import steepest_descent
from auv_mpc_ros.core.metrics import params_limits, trajectory_metrics
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.simulation import run_scenario
import numpy as np
import pytest

NOMUNK = {'vehicle': 'remus100-nomunk'}
PITCH_MAX, FIN_MAX = 0.349, 0.237


def descent(plant_params):
    return steepest_descent(make_plant(dict(load_params()['plant_simulator'], **plant_params)),
                            1.54, PITCH_MAX, FIN_MAX)


@lru_cache(maxsize=None)
def nomunk_dive():
    params = load_params()
    params['plant_simulator'].update(NOMUNK)
    trajectory = run_scenario('paper-depth', params=params, duration=580.0)
    return trajectory, trajectory_metrics(trajectory, params_limits(params))


def test_remus100_descends_steepest_at_its_pitch_limit():
    steepest = descent({})
    assert not steepest.fin_limited
    assert steepest.pitch == pytest.approx(-PITCH_MAX)
    assert abs(steepest.stern_plane) < FIN_MAX
    # Below U sin(20 deg) = 0.527 m/s: the hull flies at an angle of attack (w < 0).
    assert 0.45 < steepest.rate < 1.54 * math.sin(PITCH_MAX)


def test_the_other_remus_is_fin_limited_at_about_10_deg():
    steepest = descent(NOMUNK)
    assert steepest.fin_limited and steepest.stern_plane == FIN_MAX
    assert math.degrees(steepest.pitch) == pytest.approx(-10.2, abs=0.1)
    assert steepest.time_bound(100.0) == pytest.approx(100.0 / steepest.rate)


def test_the_bound_is_the_descent_the_vehicle_flies_at_full_stern_plane():
    trajectory, _ = nomunk_dive()
    cruise = (trajectory.time > 100.0) & (trajectory.time < 400.0)
    rate = np.polyfit(trajectory.time[cruise], trajectory.field('down')[cruise], 1)[0]
    assert rate == pytest.approx(descent(NOMUNK).rate, rel=1e-3)


def test_the_other_remus_finishes_the_100_m_dive_near_its_bound():
    # Before: the dive was never finished (300 s) and the pitch-over, slow with fins
    # half as strong, was reported unreachable for 22 control instants.
    trajectory, metrics = nomunk_dive()
    bound = descent(NOMUNK).time_bound(98.0)  # into the 2 % band
    depth = metrics['depth']
    assert depth.settling_time <= 1.05 * bound
    assert depth.overshoot <= 0.5
    assert np.abs(trajectory.field('pitch')).max() <= math.radians(20.1)
    assert not trajectory.unreachable.any()

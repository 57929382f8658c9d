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

"""Robustness of the shipped autopilot on remus100: speed schedule, currents, model errors."""

import copy
import math

from auv_mpc_ros.core.autopilot import build_axis_controller, match_plant
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.plants import initial_state, make_plant
from auv_mpc_ros.core.simulation import run_scenario
from auv_mpc_ros.core.vehicle import Commands, VehicleState
import numpy as np
import pytest

PARAMS = load_params()


def survey(**plant_overrides):
    params = copy.deepcopy(PARAMS)
    params['plant_simulator'].update(plant_overrides)
    return run_scenario('survey', 'remus100', params=params)


def assert_survey_reached(trajectory):
    late = trajectory.time >= 250.0
    assert np.abs(trajectory.output('depth')[late] - 30.0).max() < 0.05
    heading_error = np.angle(np.exp(1j * (trajectory.output('steering')[late] - math.pi / 2)))
    assert np.abs(heading_error).max() < 0.01
    assert np.abs(trajectory.output('speed')[late] - 1.0).max() < 0.01
    assert np.all(trajectory.status != 2)  # no fallback anywhere


def test_steering_and_depth_are_scheduled_on_surge_speed():
    params = match_plant(PARAMS, 'remus100')['steering_controller']
    steering = build_axis_controller('steering', params)
    assert sorted(steering.schedule) == params['model.schedule_speeds']
    slow, nominal = steering.schedule[1.0], steering.schedule[1.54]
    # Fin authority grows with u^2: the slow design sees a weaker rudder.
    assert abs(slow.model.A[1, -1]) < abs(nominal.model.A[1, -1])
    steering.step(VehicleState(u=1.54, yaw=0.0), 0.2)
    assert steering.controller is nominal
    before = steering.controller.previous_input
    result = steering.step(VehicleState(u=1.02, yaw=0.0, rudder=before), 0.2)
    assert steering.controller is slow
    assert abs(result.input - before) <= slow.limits.rate + 1e-12  # bumpless hand-over
    # The linear plant's paper model has one operating point: no schedule.
    paper = build_axis_controller('steering', match_plant(PARAMS, 'linear')['steering_controller'])
    assert paper.schedule == {}


def test_schedule_speeds_are_validated():
    params = dict(match_plant(PARAMS, 'remus100')['depth_controller'])
    params['model.schedule_speeds'] = [0.1, 1.54]
    with pytest.raises(ValueError, match='schedule_speeds'):
        build_axis_controller('depth', params)


def test_a_vehicle_started_in_a_current_is_in_equilibrium_with_it():
    params = dict(PARAMS['plant_simulator'], **{'current.speed': 0.3,
                                                'current.direction': math.pi / 2})
    plant = make_plant(params)
    state = initial_state(dict(params, **{'initial.heading': 0.0}), plant)
    assert state.u == pytest.approx(1.54) and state.v == pytest.approx(0.3)
    plant.reset(state)
    after = plant.step(Commands(thrust=state.thrust), 2.0)
    assert abs(after.v - 0.3) < 1e-3 and abs(after.pitch) < 1e-3 and abs(after.yaw) < 1e-3


@pytest.mark.parametrize('overrides', [
    {},
    {'current.speed': 0.3, 'current.direction': math.pi / 2},
    {'current.speed': 0.3, 'current.direction': math.pi},
    {'hydrodynamic_scale': 0.8},
    {'hydrodynamic_scale': 1.2},
], ids=['nominal', 'cross-current', 'head-current', 'hydro-0.8', 'hydro-1.2'])
def test_the_survey_is_flown_despite_currents_and_model_errors(overrides):
    trajectory = survey(**overrides)
    assert_survey_reached(trajectory)
    assert np.degrees(np.abs(trajectory.field('pitch')).max()) < 22.0


NOISE = {'noise.position_std': 0.02, 'noise.angle_std': 0.002,
         'noise.linear_velocity_std': 0.01, 'noise.angular_velocity_std': 0.002}


def test_the_state_filter_makes_noisy_sensors_harmless():
    filtered = survey(**NOISE)
    params = copy.deepcopy(PARAMS)
    params['plant_simulator'].update(NOISE)
    for axis in ('speed', 'steering', 'depth'):
        params[f'{axis}_controller']['estimator.enabled'] = False
    raw = run_scenario('survey', 'remus100', params=params)

    def late_rms(trajectory, axis, target):
        late = trajectory.time >= 250.0
        error = trajectory.output(axis)[late] - target
        if axis == 'steering':
            error = np.angle(np.exp(1j * error))
        return np.sqrt(np.mean(error ** 2))

    # The surge filter trusts its sensor more (its linear model is poor in a dive).
    for axis, target, bound, gain in (('depth', 30.0, 0.02, 0.5),
                                      ('steering', math.pi / 2, 0.005, 0.5),
                                      ('speed', 1.0, 0.012, 0.8)):
        assert late_rms(filtered, axis, target) < bound
        assert late_rms(filtered, axis, target) < gain * late_rms(raw, axis, target)
    assert np.all(filtered.status != 2)
    fin_activity = np.abs(np.diff(filtered.command('depth'))).sum()
    assert fin_activity < 0.5 * np.abs(np.diff(raw.command('depth'))).sum()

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

"""Autopilot quality (issue 8): fin reversals, currents, the speed loop, unreachable set points."""

import math

from auv_mpc_ros.core.autopilot import controller_from_params, match_plant, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.signal_metrics import hold_excursion, manoeuvre_reversals, reversals
import numpy as np
import pytest
from quality_runs import flown

CROSS_CURRENT = {'current.speed': 0.3, 'current.direction': math.pi / 2}
NOMUNK = {'vehicle': 'remus100-nomunk'}
#: The test vehicles of issue 8: remus100, its scaled hydrodynamics, the "other REMUS-100".
VARIANTS = {'remus100': {}, 'scale 0.8': {'hydrodynamic_scale': 0.8},
            'scale 1.2': {'hydrodynamic_scale': 1.2}, 'nomunk': NOMUNK,
            'nomunk in a cross current': dict(NOMUNK, **CROSS_CURRENT)}
#: Swing below which a fin's turning point is no reversal (1 % of the +/-0.237 rad range).
FIN_DEAD_BAND = 0.01 * 2 * 0.237


def dive_and_level_off_reversals(trajectory):
    """Stern-plane reversals in the pitch-over and around the level-off of a depth step."""
    return manoeuvre_reversals(trajectory.time, trajectory.command('depth'),
                               trajectory.setpoint('depth'), trajectory.output('depth'),
                               FIN_DEAD_BAND)


@pytest.mark.parametrize('variant', VARIANTS)
@pytest.mark.parametrize('scenario', ['paper-depth', 'survey'])
def test_at_most_two_stern_plane_reversals_per_dive_and_per_level_off(scenario, variant):
    # Before: 13 at the pitch-over and 20 at the level-off of the 100 m dive (0.27 deg band).
    trajectory, _ = flown(scenario, VARIANTS[variant])
    dive, level_off = dive_and_level_off_reversals(trajectory)
    assert dive <= 2 and level_off <= 2


@pytest.mark.parametrize('variant', VARIANTS)
@pytest.mark.parametrize('scenario', ['paper-depth', 'survey'])
def test_the_pitch_limit_is_held_on_the_nonlinear_vehicle(scenario, variant):
    # Before: 20.35 deg on the 100 m dive, 21.3 deg in the survey in a cross current.
    trajectory, metrics = flown(scenario, VARIANTS[variant])
    assert np.abs(trajectory.field('pitch')).max() <= math.radians(20.1)
    assert np.all(trajectory.status != 2)  # no QP fallback


def test_the_pitch_limit_holds_in_a_cross_current():
    trajectory, _ = flown('survey', CROSS_CURRENT)
    assert np.abs(trajectory.field('pitch')).max() <= math.radians(20.1)


def test_the_100_m_dive_settles_no_slower():
    _, metrics = flown('paper-depth')
    assert metrics['depth'].settling_time <= 200.0
    assert metrics['depth'].overshoot <= 0.5


def test_reversals_count_sign_changes_of_the_moves_above_the_dead_band():
    assert reversals([0.0, 1.0, 0.0, 1.0], 0.1) == 2
    assert reversals([0.0, 1.0, 1.05, 2.0], 0.1) == 0  # a small move is no reversal
    assert reversals([0.0, 1.0, 0.95, 2.0], 0.1) == 0
    assert reversals([0.0, 0.0, 0.0], 0.1) == 0


def test_manoeuvre_reversals_count_the_start_and_the_arrival_of_a_step():
    time = np.arange(0.0, 100.0, 1.0)
    output = np.minimum(time, 50.0)  # a 50-unit step reached at t = 50
    command = np.zeros_like(time)
    command[[2, 4]] = 1.0  # two pulses at the start: 3 reversals
    command[52] = -1.0  # one pulse at the arrival: down and back, 1 reversal
    assert manoeuvre_reversals(time, command, np.full_like(time, 50.0), output, 0.1) == (3, 1)


def test_hold_excursion_starts_once_the_output_is_on_target():
    setpoint = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0])
    error = np.array([0.0, 0.3, 0.0, 1.0, 0.5, 0.0, -0.2])
    # 0.3 while holding 0, then after the step the swing once on target: 0.2.
    assert hold_excursion(setpoint, error, 0.01) == 0.3
    assert hold_excursion(setpoint[3:], error[3:], 0.01) == 0.2


def test_metrics_report_fin_reversals_and_the_hold_excursion():
    trajectory, metrics = flown('paper-heading-step', duration=30.0)
    steering = metrics['steering']
    assert steering.reversals == reversals(trajectory.command('steering'), 0.01 * 2 * 0.237)
    assert steering.hold_excursion is not None
    assert 'reversals' in steering.to_dict() and 'hold_excursion' in steering.to_dict()


def test_a_start_in_a_cross_current_gives_no_rudder_kick_nor_heading_swing():
    # Before the current state the filter took the 0.3 m/s over-ground sway for
    # sideslip: full rudder within 1 s and a 12 deg heading swing.
    trajectory, metrics = flown('paper-depth', CROSS_CURRENT, duration=60.0)
    assert np.abs(trajectory.command('steering')).max() < math.radians(2.0)
    assert metrics['steering'].hold_excursion <= math.radians(2.0)


def test_heading_is_held_offset_free_in_a_cross_current():
    trajectory, _ = flown('paper-heading-step', CROSS_CURRENT)
    assert abs(trajectory.output('steering')[-1] - 1.0) < 1e-3


def test_the_speed_model_knows_the_propeller_lag_and_drag_of_the_vehicle():
    matched = match_plant(load_params(), 'remus100')[node_name('speed')]
    assert matched['model.actuator_time_constant'] == 0.5  # remus100's thrust lag
    assert math.isclose(matched['model.damping'], 2 * 1.62 * 1.54, rel_tol=1e-9)
    params = load_params()
    params['plant_simulator']['vehicle'] = 'remus100-nomunk'
    nomunk = match_plant(params, 'remus100')[node_name('speed')]
    assert nomunk['model.actuator_time_constant'] == 1.0  # the shaft-speed lag
    assert nomunk['model.damping'] > 3.0 * matched['model.damping']  # 6.11 u^2 N drag


@pytest.mark.parametrize('variant', VARIANTS)
def test_speed_step_is_offset_free_with_little_overshoot(variant):
    # Before: 11 % on the other REMUS-100 (6.11 u^2 N drag, 1 s propeller lag).
    _, metrics = flown('paper-speed', VARIANTS[variant])
    speed = metrics['speed']
    assert abs(speed.steady_state_error) < 1e-3
    assert speed.overshoot_percent <= 3.0


def test_an_unreachable_speed_set_point_is_reported():
    params = dict(match_plant(load_params(), 'linear')[node_name('speed')],
                  **{'limits.input_max': 3.0})
    controller = controller_from_params('speed', params)
    model = controller.model.discretise(controller.settings.sample_time)
    x, results = np.zeros(model.n_states), []
    for _ in range(300):
        result = controller.step(x, 1.54)
        results.append(result)
        x = model.A @ x + model.B[:, 0] * result.input
    assert not results[10].unreachable  # saturated, but still gaining speed
    assert results[-1].unreachable
    assert results[-1].message == 'set point 1.54 m/s not reachable: thrust at its 3.0 N limit'


def test_a_reachable_set_point_is_never_reported_unreachable():
    trajectory, _ = flown('survey')
    assert not trajectory.unreachable.any()


@pytest.mark.parametrize('variant', ['remus100', 'scale 0.8', 'scale 1.2', 'nomunk'])
def test_a_turn_moves_the_stern_plane_at_most_twice(variant):
    # Before: 9 reversals (0.3-0.9 deg) in the 1 rad turn, 13 in the survey's 90 deg turn:
    # heeled 1-2.7 deg, the body pitch rate carried r sin(roll) of the turn, oscillating
    # with the roll, which the depth MPC took for pitching.
    trajectory, _ = flown('paper-heading-step', VARIANTS[variant])
    assert reversals(trajectory.command('depth'), FIN_DEAD_BAND) <= 2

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

"""Issue 8, currents: the speed set point is through the water; turns in a current."""

import math

from auv_mpc_ros.core.current import CurrentObserver, STRAIGHT_YAW_RATE
from auv_mpc_ros.core.signal_metrics import hold_excursion
from auv_mpc_ros.core.vehicle import VehicleState
import numpy as np
import pytest
from quality_runs import flown

CROSS_CURRENT = {'current.speed': 0.3, 'current.direction': math.pi / 2}
CURRENT_VARIANTS = {'remus100': CROSS_CURRENT,
                    'scale 0.8': dict(CROSS_CURRENT, hydrodynamic_scale=0.8),
                    'scale 1.2': dict(CROSS_CURRENT, hydrodynamic_scale=1.2),
                    'nomunk': dict(CROSS_CURRENT, vehicle='remus100-nomunk')}


def heading_excursion(trajectory):
    error = np.angle(np.exp(1j * (trajectory.setpoint('steering')
                                  - trajectory.output('steering'))))
    return hold_excursion(trajectory.setpoint('steering'), error, 0.02)


@pytest.mark.parametrize('variant', CURRENT_VARIANTS)
def test_a_turn_in_a_cross_current_swings_the_heading_at_most_2_deg(variant):
    # Before: 2.8 deg on remus100, 6.6 deg on scale 0.8 (the speed loop held 1.54 m/s over
    # ground: after the turn the vehicle flew 1.3 m/s through the water, its fins weaker
    # than designed); 2.05 deg on scale 0.8 with the yaw-rate weight of 30.
    trajectory, _ = flown('paper-heading-step', CURRENT_VARIANTS[variant])
    assert heading_excursion(trajectory) <= math.radians(2.0)


def test_the_survey_turn_in_a_cross_current_swings_the_heading_at_most_2_deg():
    # Before: 3.2 deg (full opposite rudder at the end of the turn).
    trajectory, _ = flown('survey', CROSS_CURRENT, duration=150.0)
    assert heading_excursion(trajectory) <= math.radians(2.0)


def test_the_speed_set_point_is_the_speed_through_the_water():
    # After the turn the 0.3 m/s current is along the track: 1.54 m/s through the
    # water is 1.84 m/s over ground (before: 1.54 over ground, 1.24 through the water).
    trajectory, _ = flown('survey', CROSS_CURRENT, duration=150.0)
    late = trajectory.time > 140.0
    assert np.abs(trajectory.output('speed')[late] - 1.54).max() < 5e-3
    assert np.abs(trajectory.field('u')[late] - 1.84).max() < 1e-2


def test_the_other_remus_slows_down_in_a_current_with_at_most_3_percent_overshoot():
    # Before: 3.2 % (over ground, the speed loop seeing the current as a drag change).
    _, metrics = flown('survey', dict(CROSS_CURRENT, vehicle='remus100-nomunk'))
    assert metrics['speed'].overshoot_percent <= 3.0
    assert abs(metrics['speed'].steady_state_error) < 2e-3


def test_trajectory_speed_output_is_through_the_water():
    trajectory, _ = flown('survey', CROSS_CURRENT, duration=150.0)
    assert trajectory.current.tolist() == pytest.approx([0.0, 0.3, 0.0], abs=1e-12)
    along = np.cos(trajectory.field('pitch')) * np.sin(trajectory.field('yaw')) * 0.3
    assert np.allclose(trajectory.output('speed'), trajectory.field('u') - along)
    still, _ = flown('survey', {}, duration=150.0)
    assert np.array_equal(still.output('speed'), still.field('u'))


def _state(yaw, v, r=0.0):
    return VehicleState(yaw=yaw, u=1.54, v=v, r=r)


def test_the_observer_learns_the_current_across_the_hull_in_straight_flight():
    observer = CurrentObserver(current_std=0.003, measurement_std=0.01)
    for _ in range(50):  # heading north, 0.3 m/s over ground to starboard: current east
        surge = observer.update(_state(0.0, 0.3))
    assert surge == pytest.approx(0.0, abs=1e-9)  # nothing along the hull yet
    assert (observer.north, observer.east) == pytest.approx((0.0, 0.3), abs=1e-3)
    # Heading east the same current is along the hull: 0.3 m/s of surge.
    assert observer.surge(_state(math.pi / 2, 0.0)) == pytest.approx(0.3, abs=1e-3)


def test_the_observer_keeps_its_estimate_through_a_turn():
    observer = CurrentObserver(current_std=0.003, measurement_std=0.01)
    for _ in range(50):
        observer.update(_state(0.0, 0.3))
    # Turning: the sway over ground is sideslip through the water too; no update.
    observer.update(_state(0.5, -0.2, r=2.0 * STRAIGHT_YAW_RATE))
    assert (observer.north, observer.east) == pytest.approx((0.0, 0.3), abs=1e-3)
    observer.reset()
    assert (observer.north, observer.east) == (0.0, 0.0)


def test_the_observer_ignores_non_finite_measurements():
    observer = CurrentObserver(current_std=0.003, measurement_std=0.01)
    observer.update(_state(0.0, 0.3))
    before = (observer.north, observer.east)
    observer.update(_state(0.0, math.nan))
    observer.update(_state(math.inf, 0.3))
    assert (observer.north, observer.east) == before


def test_the_observer_needs_positive_noise_levels():
    with pytest.raises(ValueError, match='must be positive'):
        CurrentObserver(current_std=0.0, measurement_std=0.01)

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

"""The filtered heading hold on the scale 0.8 and 1.2 vehicles: linear loop and a noisy run."""

from pathlib import Path

from auv_mpc_ros.campaign.runs import fly, make_context
from auv_mpc_ros.campaign.spec import load_spec
from auv_mpc_ros.core.autopilot import build_axis_controller, match_plant, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.loop_analysis import closed_loop_matrix, least_damping, scaled_vehicle
import numpy as np
import pytest

PARAMS = match_plant(load_params(), 'remus100')
STEERING = PARAMS[node_name('steering')]
HEADLINE = Path(__file__).resolve().parents[1] / 'config' / 'campaigns' / \
    'survey_robustness.yaml'
#: Least damping ratio asked of every steering design with its state filter on the
#: scale 0.8 and 1.2 vehicles (the acquiring design's own worst is 0.23, at 2.2 m/s).
LEAST_DAMPING = 0.15


def _vehicle(scale: float, speed: float):
    return scaled_vehicle(PARAMS['plant_simulator'], 'steering', scale, speed,
                          STEERING['model.actuator_time_constant'])


@pytest.fixture(scope='module')
def axis():
    return build_axis_controller('steering', STEERING)


def test_the_loop_on_the_design_model_has_the_designs_eigenvalues(axis):
    controller = axis.schedule[1.54]
    loop = closed_loop_matrix(controller.model, controller)
    eigenvalues = np.linalg.eigvals(loop)
    moving = np.sort_complex(eigenvalues[np.abs(eigenvalues) > 1e-9])
    expected = np.sort_complex(controller.design.closed_loop_eigenvalues)
    np.testing.assert_allclose(moving, expected, atol=1e-9)
    with pytest.raises(ValueError, match='states'):
        closed_loop_matrix(controller.model.discretise(0.2), controller)
    with pytest.raises(ValueError, match='sample_time'):
        least_damping(loop, 0.0)


def test_least_damping_is_that_of_the_analytic_pole_pair():
    # z = exp(s Ts) for s = -1 +/- 2j: damping ratio 1 / sqrt(5); an unstable pole: < 0.
    z = np.exp((-1.0 + 2.0j) * 0.2)
    pair = np.array([[z.real, -z.imag], [z.imag, z.real]])
    assert least_damping(pair, 0.2) == pytest.approx(1.0 / np.sqrt(5.0), rel=1e-12)
    assert least_damping(np.diag([0.5, 1.1]), 0.2) == pytest.approx(-1.0)


@pytest.mark.parametrize('scale', [0.8, 1.2])
def test_the_filtered_heading_hold_is_damped_on_the_scaled_vehicles(axis, scale):
    # Before (command filter 1.0 s, R_L 100): least damping 0.01 at 1.85 m/s and unstable
    # at 2.2 m/s on the scale 0.8 vehicle, 0.09 at the survey's 1.54 m/s.
    command_filter, designs = axis.filtered_hold
    for speed, controller in designs.items():
        vehicle = _vehicle(scale, speed)
        filtered = closed_loop_matrix(vehicle, controller, axis.estimator, command_filter)
        acquiring = closed_loop_matrix(vehicle, axis.schedule[speed], axis.estimator)
        period = controller.settings.sample_time
        assert least_damping(filtered, period) >= LEAST_DAMPING, (scale, speed)
        assert least_damping(acquiring, period) >= LEAST_DAMPING, (scale, speed)


def test_a_yaw_unstable_vehicle_under_noise_holds_its_heading_after_the_turn():
    # Headline campaign run 21 (discrete MPC; hydrodynamic_scale 0.86, 0.20 m/s current,
    # the sensor noise): before, 10 s after the 90 deg turn the filtered hold took over,
    # the heading dipped 2.5 deg (the 2 % band is 1.8 deg) and settled only after 37 s.
    spec = load_spec(HEADLINE)
    run = spec.run(21)
    assert run.contender == 'discrete-mpc'
    assert run.perturbations['hydrodynamic_scale'] < 0.87
    row = fly(make_context(spec), run)
    assert row['status'] == 'ok', row
    assert row['steering.settling_time'] < 9.0

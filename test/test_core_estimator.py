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

"""The steady-state Kalman filter with an input-disturbance state."""

import math

from auv_mpc_ros.core.estimator import DisturbanceKalmanFilter
from auv_mpc_ros.core.models import depth_model, steering_model
import numpy as np
import pytest

TS = 0.2


def steering_filter(**kwargs):
    model = steering_model().discretise(TS)
    options = {'measurement_std': [0.01, 0.002, 0.002], 'process_std': 1e-3,
               'disturbance_std': 1e-2, 'wrapped_state': 2}
    options.update(kwargs)
    return model, DisturbanceKalmanFilter(model, **options)


def test_noise_is_filtered_and_a_constant_input_disturbance_is_learnt():
    model, estimator = steering_filter()
    rng = np.random.default_rng(3)
    disturbance, x, u = 0.02, np.zeros(3), 0.0
    errors, raw = [], []
    for k in range(1500):
        measured = x + rng.normal(0.0, [0.01, 0.002, 0.002])
        estimate = estimator.update(measured, u)
        u = 0.05 * math.sin(0.05 * k)
        if k > 500:
            errors.append(estimate - x)
            raw.append(measured - x)
        x = model.A @ x + model.B[:, 0] * (u + disturbance)
    errors, raw = np.array(errors), np.array(raw)
    errors[:, 2] = np.angle(np.exp(1j * errors[:, 2]))  # the estimate's heading is wrapped
    assert abs(errors.mean(axis=0)).max() < 2e-3          # unbiased despite the disturbance
    assert (errors.std(axis=0) < 0.9 * raw.std(axis=0)).all()  # and quieter than the sensors
    assert errors.std(axis=0)[0] < 0.2 * raw.std(axis=0)[0]
    assert estimator.disturbance == pytest.approx(disturbance, abs=0.005)


def test_a_heading_measurement_crossing_pi_does_not_jolt_the_estimate():
    _, estimator = steering_filter()
    for _ in range(50):
        estimator.update([0.0, 0.0, math.pi - 0.001], 0.0)
    estimate = estimator.update([0.0, 0.0, -math.pi + 0.001], 0.0)
    gap = math.remainder(estimate[2] - math.pi, 2 * math.pi)
    assert abs(gap) < 0.002 and -math.pi < estimate[2] <= math.pi


def test_an_absurd_measurement_restarts_the_filter_instead_of_poisoning_it():
    _, estimator = steering_filter()
    estimator.update([0.0, 0.0, 0.0], None)
    estimator.update([0.0, 0.0, 0.0], 0.0)
    np.testing.assert_array_equal(estimator.update([1e300, -1e300, 0.0], 0.0),
                                  [1e300, -1e300, 0.0])
    after = estimator.update([0.1, 0.0, 0.2], 0.0)
    assert np.all(np.abs(after) < 1.0)
    estimator.reset()
    np.testing.assert_array_equal(estimator.update([0.1, 0.0, 0.2], 0.0), [0.1, 0.0, 0.2])


@pytest.mark.parametrize('kwargs, message', [
    ({'measurement_std': [0.01, 0.0, 0.01]}, 'positive measurement'),
    ({'measurement_std': [0.01, 0.01]}, 'positive measurement'),
    ({'process_std': 0.0}, 'process_std'),
])
def test_bad_filter_settings_raise_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        steering_filter(**kwargs)
    with pytest.raises(ValueError, match='discrete'):
        DisturbanceKalmanFilter(depth_model(), [0.01] * 4, 1e-3, 1e-2)

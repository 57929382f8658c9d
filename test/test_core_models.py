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

"""The paper's subsystem models: numbers, structure, discretisation, augmentation."""

from auv_mpc_ros.core.models import (
    augment_continuous, augment_discrete, depth_model, LinearModel, speed_model,
    steering_model, zoh)
import numpy as np
import pytest
from scipy.linalg import eigvals, expm


def test_depth_model_is_open_loop_unstable_with_the_documented_eigenvalues():
    eigenvalues = np.sort_complex(depth_model().eigenvalues())
    expected = np.sort_complex([0.0, -4.369, 0.399 + 0.471j, 0.399 - 0.471j])
    np.testing.assert_allclose(eigenvalues, expected, atol=1e-3)


def test_depth_state_order_matches_the_printed_kinematics_rows():
    model = depth_model()
    assert model.state_names == ('w', 'q', 'z', 'theta')
    np.testing.assert_array_equal(model.A[2], [1.0, 0.0, 0.0, -1.54])  # z' = w - U theta
    np.testing.assert_array_equal(model.A[3], [0.0, 1.0, 0.0, 0.0])    # theta' = q
    np.testing.assert_array_equal(model.C, [[0.0, 0.0, 1.0, 0.0]])


def test_depth_transfer_function_has_the_right_half_plane_zero():
    model = depth_model()
    # Invariant zeros: finite generalised eigenvalues of the Rosenbrock pencil.
    system = np.block([[model.A, model.B], [model.C, np.zeros((1, 1))]])
    pencil = np.diag([1.0, 1.0, 1.0, 1.0, 0.0])
    zeros = eigvals(system, pencil)
    zeros = zeros[np.isfinite(zeros)]
    assert np.isclose(zeros.real.max(), 3.42, atol=0.01)


def test_steering_eigenvalues_and_rudder_sign():
    model = steering_model()
    np.testing.assert_allclose(np.sort(model.eigenvalues().real), [-1.529, -0.308, 0.0],
                               atol=1e-3)
    assert model.B[1, 0] < 0.0  # positive rudder yaws to port (Prestero's sign)


def test_speed_model_from_the_surge_equation():
    model = speed_model(mass=31.41, damping=4.99, thrust_deduction=0.1)
    np.testing.assert_allclose(model.A, [[0.0, 1.0], [0.0, -4.99 / 31.41]])
    np.testing.assert_allclose(model.B, [[0.0], [0.9 / 31.41]])
    # Steady speed for a constant thrust: u = (1 - t_p) T / R.
    reduced = model.select(['u'])
    assert reduced.n_states == 1
    assert np.isclose(-reduced.B[0, 0] / reduced.A[0, 0] * 5.0, 0.9 * 5.0 / 4.99)


def test_select_refuses_to_drop_a_state_that_feeds_the_output():
    with pytest.raises(ValueError, match='cannot be dropped'):
        depth_model().select(['w', 'q', 'z'])


@pytest.mark.parametrize('bad', [{'mass': 0.0}, {'damping': -1.0}, {'thrust_deduction': 1.0}])
def test_speed_model_rejects_unphysical_parameters(bad):
    with pytest.raises(ValueError):
        speed_model(**bad)


def test_linear_model_rejects_inconsistent_shapes_and_nan():
    with pytest.raises(ValueError, match='shapes'):
        LinearModel(A=np.eye(2), B=[[1.0], [0.0], [0.0]], C=[[1.0, 0.0]], state_names=('a', 'b'),
                    input_name='u', output_name='y', state_units=('', ''), input_unit='')
    with pytest.raises(ValueError, match='non-finite'):
        LinearModel(A=[[np.nan]], B=[[1.0]], C=[[1.0]], state_names=('a',), input_name='u',
                    output_name='y', state_units=('',), input_unit='')


def test_zoh_of_a_first_order_lag_is_analytic():
    Ad, Bd = zoh(np.array([[-2.0]]), np.array([[3.0]]), 0.2)
    assert np.isclose(Ad[0, 0], np.exp(-0.4))
    assert np.isclose(Bd[0, 0], 3.0 / 2.0 * (1.0 - np.exp(-0.4)))


def test_discretise_matches_the_matrix_exponential():
    model = depth_model()
    discrete = model.discretise(0.2)
    np.testing.assert_allclose(discrete.A, expm(model.A * 0.2), rtol=1e-12)
    assert discrete.sample_time == 0.2
    with pytest.raises(ValueError, match='already discrete'):
        discrete.discretise(0.2)


def test_discrete_augmentation_predicts_the_output_increment():
    model = steering_model().discretise(0.2)
    A, B, C = augment_discrete(model)
    rng = np.random.default_rng(1)
    x0, x1 = rng.normal(size=3), rng.normal(size=3)
    du = 0.05
    x2 = model.A @ x1 + model.B[:, 0] * (0.1 + du) - (model.A @ x0 + model.B[:, 0] * 0.1) + x1
    # Augmented state [x1 - x0; y1] steps to [x2 - x1; y2].
    augmented = np.append(x1 - x0, model.C @ x1)
    stepped = A @ augmented + B[:, 0] * du
    np.testing.assert_allclose(stepped[:3], x2 - x1, atol=1e-12)
    np.testing.assert_allclose(stepped[3], model.C @ x2, atol=1e-12)
    np.testing.assert_array_equal(C, [[0.0, 0.0, 0.0, 1.0]])


def test_continuous_augmentation_is_the_papers_eq_11():
    model = depth_model()
    A, B, C = augment_continuous(model)
    np.testing.assert_array_equal(A[:4, :4], model.A)
    np.testing.assert_array_equal(A[4, :4], model.C[0])
    np.testing.assert_array_equal(B[:4], model.B)
    assert B[4, 0] == 0.0 and A[4, 4] == 0.0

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

"""The paper's linear plant: exact ZOH, kinematics, trim, saturation, noise and time keeping."""

from auv_mpc_ros.core.actuators import ActuatorLimits
from auv_mpc_ros.core.linear_plant import LinearPlant
from auv_mpc_ros.core.models import depth_model, speed_model, steering_model
from auv_mpc_ros.core.plant_base import NoiseStd, SensorNoise
from auv_mpc_ros.core.vehicle import Commands, VehicleState
import numpy as np
import pytest
from scipy.linalg import expm

LINEAR_FIELDS = ('u', 'v', 'r', 'yaw', 'w', 'q', 'down', 'pitch')


def _block_model():
    models = (speed_model().select(['u']), steering_model(), depth_model())
    n = sum(model.n_states for model in models)
    a = np.zeros((n, n))
    b = np.zeros((n, 3))
    row = 0
    for column, model in enumerate(models):
        a[row:row + model.n_states, row:row + model.n_states] = model.A
        b[row:row + model.n_states, column] = model.B[:, 0]
        row += model.n_states
    return a, b


def test_zoh_matches_matrix_exponential_over_many_steps():
    plant = LinearPlant(dt=0.01)
    initial = VehicleState(u=1.2, v=0.05, r=-0.02, yaw=0.3, w=0.1, q=0.01, down=5.0, pitch=0.05)
    plant.reset(initial)
    commands = Commands(thrust=6.0, rudder=0.1, stern_plane=-0.05)
    plant.step(commands, 2.0)
    a, b = _block_model()
    x0 = np.array([getattr(initial, name) for name in LINEAR_FIELDS])
    block = np.zeros((11, 11))
    block[:8, :8] = a
    block[:8, 8:] = b
    phi = expm(block * 2.0)
    expected = phi[:8, :8] @ x0 + phi[:8, 8:] @ np.array([6.0, 0.1, -0.05])
    actual = np.array([getattr(plant.state, name) for name in LINEAR_FIELDS])
    np.testing.assert_allclose(actual, expected, rtol=1e-10, atol=1e-12)
    assert plant.time == pytest.approx(2.0)


def test_speed_is_first_order_with_the_params_file_time_constant():
    plant = LinearPlant(dt=0.01, speed=speed_model(mass=31.41, damping=4.99,
                                                   thrust_deduction=0.1))
    plant.reset(VehicleState(u=1.54))
    plant.step(Commands(thrust=0.0), 3.0)
    assert plant.state.u == pytest.approx(1.54 * np.exp(-4.99 / 31.41 * 3.0), rel=1e-12)


def test_trim_thrust_holds_speed_straight_ahead():
    plant = LinearPlant()
    trim = plant.trim_thrust(1.54)
    assert trim == pytest.approx(4.99 * 1.54 / 0.9)
    plant.reset(VehicleState(u=1.54, yaw=0.4, thrust=trim))
    state = plant.step(Commands(thrust=trim), 10.0)
    assert state.u == pytest.approx(1.54, abs=1e-12)
    assert state.north == pytest.approx(15.4 * np.cos(0.4), rel=1e-12)
    assert state.east == pytest.approx(15.4 * np.sin(0.4), rel=1e-12)
    assert (state.v, state.r, state.w, state.q, state.down, state.pitch) == (0.0,) * 6


def test_positive_rudder_turns_to_port_and_positive_stern_plane_pitches_down():
    plant = LinearPlant()
    plant.reset(VehicleState(u=1.54))
    state = plant.step(Commands(thrust=plant.trim_thrust(1.54), rudder=0.1, stern_plane=0.1),
                       1.0)
    assert state.r < 0.0 and state.yaw < 0.0
    assert state.q < 0.0 and state.pitch < 0.0


def test_actuator_fields_are_the_applied_commands_and_limits_saturate():
    free = LinearPlant()
    free.reset(VehicleState())
    state = free.step(Commands(thrust=20.0, rudder=0.5, stern_plane=-0.5), 0.2)
    assert (state.thrust, state.rudder, state.stern_plane) == (20.0, 0.5, -0.5)
    limited = LinearPlant(limits=ActuatorLimits())
    limited.reset(VehicleState())
    state = limited.step(Commands(thrust=20.0, rudder=0.5, stern_plane=-0.5), 0.2)
    assert (state.thrust, state.rudder, state.stern_plane) == (11.0, 0.237, -0.237)


def test_step_duration_must_be_whole_steps():
    plant = LinearPlant(dt=0.01)
    plant.reset(VehicleState())
    with pytest.raises(ValueError, match='whole number'):
        plant.step(Commands(), 0.015)
    with pytest.raises(ValueError, match='whole number'):
        plant.step(Commands(), 0.0)
    for _ in range(50):
        plant.step(Commands(), 0.2)
    assert plant.time == pytest.approx(10.0, abs=1e-12)


def test_bad_models_and_commands_are_rejected():
    with pytest.raises(ValueError, match='input'):
        LinearPlant(steering=depth_model())
    with pytest.raises(ValueError, match='continuous'):
        LinearPlant(depth=depth_model().discretise(0.2))
    plant = LinearPlant()
    plant.reset(VehicleState())
    with pytest.raises(ValueError, match='finite'):
        plant.step(Commands(thrust=float('nan')), 0.2)


def test_noise_is_seeded_and_reset_restarts_it():
    noise = SensorNoise(NoiseStd(position=0.5, angle=0.01, linear_velocity=0.02,
                                 angular_velocity=0.003), seed=7)
    plant = LinearPlant(noise=noise)
    plant.reset(VehicleState(u=1.54, down=10.0))
    first = [plant.measure() for _ in range(3)]
    assert first[0] != first[1]
    assert first[0].rudder == 0.0 and first[0].down != 10.0
    assert plant.state.down == 10.0
    plant.reset(VehicleState(u=1.54, down=10.0))
    assert [plant.measure() for _ in range(3)] == first
    other = LinearPlant(noise=SensorNoise(NoiseStd(position=0.5), seed=8))
    other.reset(VehicleState(u=1.54, down=10.0))
    assert other.measure().down != first[0].down
    quiet = LinearPlant()
    quiet.reset(VehicleState(down=3.0))
    assert quiet.measure() == quiet.state

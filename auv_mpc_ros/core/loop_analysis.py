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

"""
The sampled closed loop of one fin axis on a vehicle it was not designed on.

A design is made on the nominal model and flies vehicles whose hydrodynamics
differ (the campaigns' hydrodynamic_scale 0.8-1.2).  Linearised, the whole loop
is one matrix: the vehicle's ZOH model (its actuator included) driven by the
published command, the steady-state Kalman filter of the measured state, the
MPC's unconstrained law on the estimate (its velocity form remembers the last
state and input) and, for a filtered hold design, the command filter whose state
stands in for the actuator's.  Its eigenvalues say whether the design is stable
on that vehicle and how damped (no constraint active, no noise, no current).
"""

import cmath
from typing import Mapping, Optional

import numpy as np

from .axis_controller import CommandFilter
from .controller import Controller
from .estimator import DisturbanceKalmanFilter
from .linearisation import linearise
from .models import LinearModel, with_actuator_lag, zoh
from .plants import make_plant


def scaled_vehicle(plant_params: Mapping, axis: str, scale: float, speed: float,
                   actuator_time_constant: float) -> LinearModel:
    """
    Linearise the remus100 plant with every hydrodynamic coefficient x ``scale``.

    :param plant_params: the plant simulator's params (``plant`` remus100 or a
        vehicle file); its ``hydrodynamic_scale`` is replaced by ``scale``.
    :param axis: steering or depth.
    :param speed: surge speed of the operating point (m/s).
    :param actuator_time_constant: the fin servo's lag (s), appended as the last state.
    """
    plant = make_plant(dict(plant_params, hydrodynamic_scale=scale))
    return with_actuator_lag(linearise(plant, speed)[axis], actuator_time_constant)


def closed_loop_matrix(vehicle: LinearModel, controller: Controller,
                       estimator: Optional[DisturbanceKalmanFilter] = None,
                       command_filter: Optional[CommandFilter] = None) -> np.ndarray:
    """
    Return the matrix of the sampled loop of ``controller`` flying ``vehicle``.

    The loop state is [x; f; x_hat; x_m(k-1); u(k-1); c(k-1)]: the vehicle state x
    (measured whole, as the filter assumes), the command filter's state f (with
    ``command_filter``), the filter's estimate x_hat (with ``estimator``), and the
    MPC's memory; c is the published command (u, or the filter's mean over the
    period), which drives the vehicle and the estimator.

    :param vehicle: continuous-time model with the states of ``controller.model``
        (e.g. the linearised vehicle with its servo lag).
    :param controller: the discrete design (its K_mpc and sample time).
    :param estimator: the state filter the axis flies with (None: the true state).
    :param command_filter: the filter of a filtered hold design (None: none).
    """
    n = controller.model.n_states
    if vehicle.is_discrete or vehicle.n_states != n:
        raise ValueError(f'the vehicle needs a continuous model with the {n} states '
                         f'{controller.model.state_names}')
    vehicle_A, vehicle_B = zoh(vehicle.A, vehicle.B, controller.settings.sample_time)
    gain = controller.design.K_mpc[0]
    update = None if estimator is None else estimator.update_matrix
    filtered = 0 if command_filter is None else 1
    extra = 0 if update is None else update.shape[0]
    i_filter, i_estimate = n, n + filtered
    i_memory = i_estimate + extra
    i_input = i_memory + n
    i_command = i_input + 1
    size = i_command + 1

    def unit(index: int) -> np.ndarray:
        row = np.zeros(size)
        row[index] = 1.0
        return row

    measured = np.zeros((n, size))
    measured[:, :n] = np.eye(n)
    estimate = measured
    if update is not None:  # x_hat+ = U_x x_hat + U_u c(k-1) + U_y y
        new_estimate = update[:, -n:] @ measured
        new_estimate[:, i_estimate:i_memory] += update[:, :extra]
        new_estimate[:, i_command] += update[:, extra]
        estimate = new_estimate[:n]
    mpc_state = estimate.copy()
    if filtered:
        mpc_state[-1] = unit(i_filter)
    # Delta u = -K [x_m - x_m(k-1); y - r] with r = 0, u = u(k-1) + Delta u.
    memory = np.zeros((n, size))
    memory[:, i_memory:i_input] = np.eye(n)
    move = -gain[:n] @ (mpc_state - memory) - gain[n] * mpc_state[controller.output_index]
    input_now = move + unit(i_input)
    command = input_now
    loop = np.zeros((size, size))
    if filtered:
        command = (1.0 - command_filter.mean_weight) * input_now \
            + command_filter.mean_weight * unit(i_filter)
        loop[i_filter] = command_filter.decay * unit(i_filter) \
            + (1.0 - command_filter.decay) * input_now
    loop[:n] = vehicle_A @ measured + np.outer(vehicle_B[:, 0], command)
    if update is not None:
        loop[i_estimate:i_memory] = new_estimate
    loop[i_memory:i_input] = mpc_state
    loop[i_input] = input_now
    loop[i_command] = command
    return loop


def least_damping(matrix: np.ndarray, sample_time: float) -> float:
    """
    Return the least damping ratio of a sampled loop's poles (negative: unstable).

    Each eigenvalue z != 0 is the pole s = ln(z) / Ts; its damping ratio is
    -Re(s) / |s| (1 for a stable real pole, below 0 for any unstable pole).
    """
    if not sample_time > 0.0:
        raise ValueError(f'sample_time must be positive, got {sample_time}')
    ratios = [-pole.real / abs(pole) for pole in
              (cmath.log(z) / sample_time for z in np.linalg.eigvals(matrix) if abs(z) > 1e-9)
              if abs(pole) > 0.0]
    return min(ratios, default=1.0)

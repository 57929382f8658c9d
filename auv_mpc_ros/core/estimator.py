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
Steady-state Kalman filter for one subsystem, with an input-disturbance state.

The velocity-form MPC differences its measurements (Delta x_m), which turns
sensor noise into large, fast state increments; filtering the state first keeps
the predictions sane.  The filter's model is the controller's own, augmented
with a constant input disturbance d (x+ = A x + B (u + d), d+ = d) so that the
estimate stays unbiased, and the loop offset-free, under model error.

In a current the navigation sensors measure velocity over ground, while the
hydrodynamics (the model) act on velocity through the water.  With a current
state c (one body-axis current component, a random walk) the filter measures
v_ground = v + c and integrates c into the positions that move with the
ground velocity (depth for heave), so the controller gets the water-relative
velocity: a start in a cross current no longer looks like a sideslip to be
corrected with full rudder.
"""

from typing import Optional, Sequence, Tuple

import numpy as np

from .frames import wrap_angle
from .models import IMPLAUSIBLE, LinearModel

# scipy.linalg (~0.1 s to import) is imported where used: a run started from the autopilot
# cache (core/autopilot_cache.py) designs nothing and never needs it.


class DisturbanceKalmanFilter:
    """
    Estimate the state of a sampled model from noisy measurements of every state.

    Each sample, ``update(measured, previous_input)`` predicts the estimate over
    the last period with the input that was applied and corrects it with the
    new measurement, in one product: x+ = (I - L C)(A x + B u) + L y.
    """

    def __init__(self, model: LinearModel, measurement_std: Sequence[float],
                 process_std: float, disturbance_std: float,
                 wrapped_state: Optional[int] = None, current_state: Optional[int] = None,
                 current_std: float = 0.0, current_integrators: Tuple[int, ...] = (),
                 disturbance_input: Optional[np.ndarray] = None):
        """
        Design the steady-state gain.

        :param model: discrete model (``model.discretise(Ts)``).
        :param measurement_std: sensor noise standard deviation of each state (state units).
        :param process_std: process noise on each state per sample (state units).
        :param disturbance_std: random-walk rate of the input disturbance (input unit/sample).
        :param wrapped_state: index of an angle state whose innovation is wrapped.
        :param current_state: index of the velocity state measured over ground (with
            the current added); None: no current state.
        :param current_std: random-walk rate of the current (state unit per sample).
        :param current_integrators: indices of the states whose rate includes the
            current (ground-velocity kinematics, e.g. depth for heave).
        :param disturbance_input: how d enters the sampled state (default the input's
            B); with an actuator-lag model, the actuator's effect on the vehicle states,
            so that d models a force (e.g. drag error), not a bias of the measured actuator.
        """
        if not model.is_discrete:
            raise ValueError('DisturbanceKalmanFilter needs a discrete model')
        n = model.n_states
        measurement_std = np.asarray(measurement_std, dtype=float)
        if measurement_std.shape != (n,) or not np.all(measurement_std > 0.0):
            raise ValueError(f'need {n} positive measurement standard deviations, got '
                             f'{measurement_std.tolist()}')
        if not (process_std > 0.0 and disturbance_std > 0.0):
            raise ValueError('process_std and disturbance_std must be positive')
        extra = 1 if current_state is None else 2
        if current_state is not None and not (0 <= current_state < n and current_std > 0.0):
            raise ValueError(f'current_state must index one of the {n} states and '
                             f'current_std be positive, got {current_state}, {current_std}')
        A = np.eye(n + extra)
        A[:n, :n] = model.A
        A[:n, n] = model.B[:, 0] if disturbance_input is None else disturbance_input
        B = np.append(model.B[:, 0], np.zeros(extra))[:, None]
        C = np.hstack([np.eye(n), np.zeros((n, extra))])
        noise = [process_std ** 2] * n + [disturbance_std ** 2]
        if current_state is not None:
            C[current_state, n + 1] = 1.0
            for row in current_integrators:
                A[row, n + 1] = model.sample_time
            noise.append(current_std ** 2)
        Q = np.diag(noise)
        R = np.diag(measurement_std ** 2)
        from scipy.linalg import solve_discrete_are
        P = solve_discrete_are(A.T, C.T, Q, R)
        self.gain = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
        correct = np.eye(n + extra) - self.gain @ C
        # [x+] = [(I - LC) A | (I - LC) B | L] [x; u; y]
        self._update = np.hstack([correct @ A, correct @ B, self.gain])
        self._buffer = np.empty(self._update.shape[1])
        self._n = n
        self._extra = extra
        self._current_state = current_state
        self._model_A, self._model_B = model.A, model.B[:, 0]
        self._wrapped = wrapped_state
        self._estimate = None

    def _initial_estimate(self, measured: Sequence[float],
                          previous_input: Optional[float]) -> np.ndarray:
        """
        Start from the measurement, no disturbance and (with a current state) trim flight.

        The water-relative velocity is taken at the equilibrium of its own model row
        given the other states and the input, the rest of the measured velocity is the
        current: a vehicle started (or restarted) in steady flight in a current is
        seen in equilibrium, not sideslipping at the current's speed.
        """
        estimate = np.append(np.asarray(measured, dtype=float), np.zeros(self._extra))
        i = self._current_state
        if i is not None:
            row = self._model_A[i].copy()
            row[i] = 0.0
            u = 0.0 if previous_input is None else previous_input
            water = (row @ estimate[:self._n] + self._model_B[i] * u) / (1.0 - self._model_A[i, i])
            estimate[self._n + 1] = estimate[i] - water
            estimate[i] = water
        return estimate

    @property
    def update_matrix(self) -> np.ndarray:
        """
        Return [(I - L C) A | (I - L C) B | L]: x+ = this @ [x; u; y] (a copy).

        x is the filter's state (the model's, then the disturbance's and the
        current's), u the input applied over the last period, y the measurement.
        """
        return self._update.copy()

    def reset(self) -> None:
        """Forget the estimate; the next measurement is taken as it is."""
        self._estimate = None

    @property
    def disturbance(self) -> float:
        """Return the estimated input disturbance d (input unit), 0.0 before any update."""
        return 0.0 if self._estimate is None else float(self._estimate[self._n])

    @property
    def current(self) -> float:
        """Return the estimated current component (state unit), 0.0 without a current state."""
        if self._estimate is None or self._extra == 1:
            return 0.0
        return float(self._estimate[self._n + 1])

    def update(self, measured: Sequence[float], previous_input: Optional[float]) -> np.ndarray:
        """
        Return the filtered state for this sample (state units).

        :param measured: the measured state now.
        :param previous_input: the input applied since the last update (input
            unit); None restarts the filter from the measurement.
        An absurd measurement (beyond 1e100 in magnitude) is passed through
        unfiltered and restarts the filter, so it can neither overflow nor poison
        the estimates after it.  Non-finite measurements must not reach the filter.
        """
        n, extra, estimate = self._n, self._extra, self._estimate
        if max(map(abs, measured)) > IMPLAUSIBLE:
            self._estimate = None
            return np.array(measured, dtype=float)
        if estimate is None or previous_input is None:
            self._estimate = self._initial_estimate(measured, previous_input)
            return self._estimate[:n]
        buffer = self._buffer
        buffer[:n + extra] = estimate
        buffer[n + extra] = previous_input
        buffer[n + extra + 1:] = measured
        wrapped = self._wrapped
        if wrapped is not None:  # measure the angle on the estimate's side of +/-pi
            buffer[n + extra + 1 + wrapped] = estimate[wrapped] + wrap_angle(
                float(measured[wrapped] - estimate[wrapped]))
        estimate = self._update @ buffer
        if wrapped is not None:
            estimate[wrapped] = wrap_angle(float(estimate[wrapped]))
        self._estimate = estimate
        return estimate[:n]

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
"""

from typing import Optional, Sequence

import numpy as np
from scipy.linalg import solve_discrete_are

from .frames import wrap_angle
from .models import IMPLAUSIBLE, LinearModel


class DisturbanceKalmanFilter:
    """
    Estimate the state of a sampled model from noisy measurements of every state.

    Each sample, ``update(measured, previous_input)`` predicts the estimate over
    the last period with the input that was applied and corrects it with the
    new measurement, in one product: x+ = (I - L C)(A x + B u) + L y.
    """

    def __init__(self, model: LinearModel, measurement_std: Sequence[float],
                 process_std: float, disturbance_std: float,
                 wrapped_state: Optional[int] = None):
        """
        Design the steady-state gain.

        :param model: discrete model (``model.discretise(Ts)``).
        :param measurement_std: sensor noise standard deviation of each state (state units).
        :param process_std: process noise on each state per sample (state units).
        :param disturbance_std: random-walk rate of the input disturbance (input unit/sample).
        :param wrapped_state: index of an angle state whose innovation is wrapped.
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
        A = np.block([[model.A, model.B], [np.zeros((1, n)), np.ones((1, 1))]])
        B = np.append(model.B[:, 0], 0.0)[:, None]
        C = np.hstack([np.eye(n), np.zeros((n, 1))])
        Q = np.diag(np.append(np.full(n, process_std ** 2), disturbance_std ** 2))
        R = np.diag(measurement_std ** 2)
        P = solve_discrete_are(A.T, C.T, Q, R)
        self.gain = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
        correct = np.eye(n + 1) - self.gain @ C
        # [x+] = [(I - LC) A | (I - LC) B | L] [x; u; y]
        self._update = np.hstack([correct @ A, correct @ B, self.gain])
        self._buffer = np.empty(self._update.shape[1])
        self._n = n
        self._wrapped = wrapped_state
        self._estimate = None

    def reset(self) -> None:
        """Forget the estimate; the next measurement is taken as it is."""
        self._estimate = None

    @property
    def disturbance(self) -> float:
        """Return the estimated input disturbance d (input unit), 0.0 before any update."""
        return 0.0 if self._estimate is None else float(self._estimate[-1])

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
        n, estimate = self._n, self._estimate
        if max(map(abs, measured)) > IMPLAUSIBLE:
            self._estimate = None
            return np.array(measured, dtype=float)
        if estimate is None or previous_input is None:
            self._estimate = np.append(measured, 0.0)
            return self._estimate[:n]
        buffer = self._buffer
        buffer[:n + 1] = estimate
        buffer[n + 1] = previous_input
        buffer[n + 2:] = measured
        wrapped = self._wrapped
        if wrapped is not None:  # measure the angle on the estimate's side of +/-pi
            buffer[n + 2 + wrapped] = estimate[wrapped] + wrap_angle(
                float(measured[wrapped] - estimate[wrapped]))
        estimate = self._update @ buffer
        if wrapped is not None:
            estimate[wrapped] = wrap_angle(float(estimate[wrapped]))
        self._estimate = estimate
        return estimate[:n]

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
The paper's continuous-time Laguerre MPC, eq. (14)-(15), flown at a sample time Ts.

The plan is a continuous input-rate trajectory u'(tau) = L(tau)^T eta over
the prediction time Tp (Laguerre pole p, N terms), optimised on the
derivative-augmented model x = [x_m'; y - r] of
:func:`~auv_mpc_ros.core.models.augment_continuous`
(:func:`~auv_mpc_ros.core.design.design_continuous`).  The receding-horizon
law keeps u'(0) = -K_mpc x, implemented as in Wang (2009, ch. 7):

* x_m'(t_k) is estimated by the backward difference (x_m(t_k) - x_m(t_k - Ts)) / Ts;
* the input moves by u(t_k) = u(t_k - Ts) + Ts u'(t_k) and is held over [t_k, t_k + Ts);
* constraints are imposed on the sampled future trajectory tau_i = i Ts:
  input rate Ts |u'(tau_i)| <= rate and input u(t_k - Ts) + Ts sum_{j <= i}
  u'(tau_j) within its limits on the first ``input_constraint_samples``
  samples, each state limit on x_m(t_k + tau_{i+1}) for i = 0 .. Np - 1,
  Np = Tp / Ts, predicted exactly by the block exponential of
  [x; Laguerre state; int x_m'].

Why only the first input samples: with N Laguerre functions of one pole, the
best plan that keeps the input within its limits over all of Tp often starts
with u'(0) ~ 0 and acts later; replanned every Ts it never acts (a thrust
step-down then stalls).  Constraining the near future only, as Wang advises
for this law, keeps the first move; the saturation of the applied input
still enforces the limits exactly.

Everything else (the QP, its whitening by Omega = U^T U, soft state limits,
fallbacks, memory and bumpless reset) is :class:`~auv_mpc_ros.core.controller.Controller`'s.
"""

import math
from typing import Any, Mapping, Sequence

import numpy as np

from .config import require_params
from .control_law import InputLimits, StateLimit
from .controller import Controller, MpcSettings
from .design import design_continuous, MpcDesign
from .models import LinearModel


class ContinuousController(Controller):
    """
    Continuous-time Laguerre MPC of one subsystem, with integral action and constraints.

    Same interface as :class:`~auv_mpc_ros.core.controller.Controller`; the
    ``settings`` give Ts, N and the weights (``laguerre_pole`` and
    ``prediction_horizon`` of a discrete design are not used).
    """

    def __init__(self, model: LinearModel, settings: MpcSettings, limits: InputLimits,
                 state_limits: Sequence[StateLimit] = (), wrap_output: bool = False,
                 pole: float = 1.0, prediction_time: float = 10.0,
                 input_constraint_samples: int = 5):
        """
        Design the controller.

        :param model: continuous-time model of the subsystem.
        :param settings: sample time Ts (s), Laguerre terms N and weights.
        :param limits: input magnitude and rate (per Ts) limits.
        :param state_limits: soft state limits on the sampled future trajectory.
        :param wrap_output: treat the output as an angle.
        :param pole: continuous Laguerre pole p (1/s), > 0.
        :param prediction_time: Tp (s), at least one sample time.
        :param input_constraint_samples: samples tau_0 .. tau_{n-1} on which the input and
            rate limits are imposed (the state limits hold over all of Tp).
        """
        if not (math.isfinite(prediction_time) and prediction_time >= settings.sample_time):
            raise ValueError(f'prediction time must be >= the sample time '
                             f'{settings.sample_time} s, got {prediction_time}')
        if not (isinstance(input_constraint_samples, int) and input_constraint_samples >= 1):
            raise ValueError(f'input_constraint_samples must be a whole number >= 1, got '
                             f'{input_constraint_samples!r}')
        self.input_constraint_samples = input_constraint_samples
        self.pole = float(pole)
        self.prediction_time = float(prediction_time)
        super().__init__(model, settings, limits, state_limits, wrap_output)

    def _design(self) -> MpcDesign:
        settings = self.settings
        return design_continuous(self.model, self.pole, settings.laguerre_terms,
                                 self.prediction_time,
                                 R=settings.input_rate_weight / settings.output_weight)

    def _sampled_prediction(self):
        design, n_m = self.design, self.model.n_states
        period = self.settings.sample_time
        samples = max(1, int(round(self.prediction_time / period)))
        n, terms = design.A.shape[0], design.terms
        # w = [x; zeta; s] with u' = L(0)^T zeta, zeta' = A_p^T zeta (zeta(0) = eta) and
        # s' = x_m' (so s(tau) = x_m(t_k + tau) - x_m(t_k)).
        size = n + terms + n_m
        G = np.zeros((size, size))
        G[:n, :n] = design.A
        G[:n, n:n + terms] = design.B @ design.L0[None, :]
        G[n:n + terms, n:n + terms] = design.A_laguerre.T
        G[n + terms:, :n_m] = np.eye(n_m)
        from scipy.linalg import expm  # only when designing (see core/design.py)
        transition = expm(G * period)
        rates = np.empty((samples, terms))
        free = np.empty((samples, n_m, n))
        forced = np.empty((samples, n_m, terms))
        power = np.eye(size)
        for i in range(samples):
            rates[i] = period * (design.L0 @ power[n:n + terms, n:n + terms])
            power = transition @ power
            free[i] = power[n + terms:, :n]
            forced[i] = power[n + terms:, n:n + terms]
        return rates[:self.input_constraint_samples], free, forced

    def augmented_state(self, state: np.ndarray, setpoint: float) -> np.ndarray:
        """Form [x_m'(k); y(k) - r], x_m' by the backward difference over one period."""
        x = super().augmented_state(state, setpoint)
        x[:-1] /= self.settings.sample_time
        return x


def continuous_from_params(params: Mapping[str, Any], model: LinearModel, settings: MpcSettings,
                           limits: InputLimits, state_limits: Sequence[StateLimit],
                           wrap_output: bool) -> ContinuousController:
    """
    Build the continuous law of a controller's flat params (``continuous.*``, ``mpc.*``).

    ``continuous.laguerre_pole`` (1/s) and ``continuous.prediction_time`` (s) shape
    the plan; Ts, N and the weights are ``settings``'.  ValueError names the parameters.
    """
    names = ('continuous.laguerre_pole', 'continuous.prediction_time',
             'continuous.input_constraint_samples')
    require_params(params, names)
    try:
        return ContinuousController(model, settings, limits, state_limits, wrap_output,
                                    pole=params['continuous.laguerre_pole'],
                                    prediction_time=params['continuous.prediction_time'],
                                    input_constraint_samples=params[
                                        'continuous.input_constraint_samples'])
    except (ValueError, TypeError) as error:
        raise ValueError(f'continuous.* parameters: {error}') from None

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
Receding-horizon Laguerre MPC with input, rate and state constraints.

Each step builds the augmented state x = [Delta x_m(k); y(k) - r] from the
measured state and the controller's memory, takes the unconstrained optimum
eta = -Omega^-1 Psi x, and only when that violates a constraint over the
horizon solves the QP

    min  eta^T Omega eta + 2 eta^T Psi x + rho |eps|^2 + rho_1 sum(eps)
    s.t. |Delta u(k+i)| <= rate,  u_min <= u(k+i) <= u_max,
         lower - eps <= x_m,s(k+m) <= upper + eps,  eps >= 0,

with DAQP (a dual active-set solver), whitened by Omega = U^T U and warm-started
with the previous active set (:mod:`~auv_mpc_ros.core.mpc_qp` builds and solves
it).  State limits are soft so the QP is never infeasible; if the solver still
fails, the saturated unconstrained law is used.
"""

from dataclasses import dataclass
import math
import time
from typing import Optional, Sequence, Tuple

import numpy as np

from .control_law import InputLimits, StateLimit, StepResult, StepStatus
from .design import design_discrete, discrete_prediction, MpcDesign
from .frames import wrap_angle
from .models import IMPLAUSIBLE, LinearModel
from .mpc_qp import MpcQp

# scipy.linalg (~0.1 s to import) is imported where used: a run started from the autopilot
# cache (core/autopilot_cache.py) designs nothing and never needs it.

#: Control periods at an input limit without progress before a set point is called unreachable.
UNREACHABLE_PERIODS = 25
#: Constraint violation (in the constraint's units) tolerated before solving the QP.
_FEASIBILITY_TOLERANCE = 1e-9
#: Fraction of the input range within which the input sits at a limit.
_LIMIT_TOLERANCE = 1e-9
#: Relative shrink of |output error| over those periods that counts as progress: 0.1 %
#: (a set point at least 5000 s away at that rate); 1 % flagged the pitch-over of a
#: vehicle whose weak fins need 460 s for a 100 m dive (0.21 m/s at full stern plane).
_PROGRESS = 0.001


@dataclass(frozen=True)
class MpcSettings:
    """
    Tuning of a discrete Laguerre MPC.

    :param sample_time: control period Ts (s).
    :param laguerre_pole: discrete Laguerre pole a in [0, 1).
    :param laguerre_terms: number of Laguerre terms N (the control horizon).
    :param prediction_horizon: Np (samples).
    :param output_weight: weight on the squared output error (Q = w C^T C).
    :param input_rate_weight: weight on the Laguerre coefficients (sum of Delta u^2).
    :param increment_weights: (state name, weight) pairs: weights on the squared
        per-sample increments (Delta x)^2 of model states, relative to the output
        weight, e.g. on Delta theta = q Ts (pitch rate) and Delta q (pitch
        acceleration): a ride-quality cost that makes manoeuvres smooth.
    :param error_max: largest output error the MPC acts on (output unit): a set-point
        governor.  The MPC predicts with a constant set point; a step far beyond
        what the constraints allow over the horizon makes the QP a minimum-time
        problem whose solutions jump between vertices (fin chatter).  Given at most
        ``error_max``, the vehicle flies a large step as a set point kept that far
        ahead of it; near the set point nothing changes (offset-free as before).
    """

    sample_time: float = 0.2
    laguerre_pole: float = 0.5
    laguerre_terms: int = 5
    prediction_horizon: int = 50
    output_weight: float = 1.0
    input_rate_weight: float = 1.0
    increment_weights: Tuple[Tuple[str, float], ...] = ()
    error_max: float = math.inf

    def __post_init__(self):
        if not self.sample_time > 0.0:
            raise ValueError(f'sample_time must be positive, got {self.sample_time}')
        if not self.output_weight > 0.0:
            raise ValueError(f'output_weight must be positive, got {self.output_weight}')
        if not (isinstance(self.laguerre_terms, int) and isinstance(self.prediction_horizon, int)):
            raise ValueError('laguerre_terms and prediction_horizon must be integers')
        if self.laguerre_terms > self.prediction_horizon:
            raise ValueError(
                f'laguerre_terms ({self.laguerre_terms}) cannot exceed the prediction '
                f'horizon ({self.prediction_horizon})')
        if not self.error_max > 0.0:
            raise ValueError(f'error_max must be positive, got {self.error_max}')
        if not all(weight >= 0.0 for _, weight in self.increment_weights):
            raise ValueError(f'increment weights must be >= 0, got {self.increment_weights}')


class Controller:
    """
    Laguerre DMPC for one subsystem, with integral action and constraints.

    ``step(state, setpoint)`` is the receding-horizon law at the sample time: it
    returns the input to hold until the next step and keeps the previous state
    and input as its memory.  ``reset()`` forgets that memory (the next step is
    then bumpless from the input given to ``reset``).
    """

    def __init__(self, model: LinearModel, settings: MpcSettings, limits: InputLimits,
                 state_limits: Sequence[StateLimit] = (), wrap_output: bool = False):
        """
        Design the controller.

        :param model: continuous-time model of the subsystem (discretised here by ZOH).
        :param settings: MPC tuning.
        :param limits: input magnitude and rate limits.
        :param state_limits: soft state limits over the prediction horizon.
        :param wrap_output: treat the output as an angle (errors wrapped to (-pi, pi]).
        """
        if model.is_discrete:
            raise ValueError('Controller needs the continuous-time model; it discretises it')
        self.model = model
        self.settings = settings
        self.limits = limits
        self.state_limits = tuple(state_limits)
        self.wrap_output = wrap_output
        self.design: MpcDesign = self._design()
        self.output_index = int(np.flatnonzero(model.C[0])[0])
        #: The constrained QP over the horizon (solved only when the optimum violates it).
        self.qp = MpcQp(model, self.design, limits, self.state_limits,
                        self._sampled_prediction())
        self._context = np.zeros(self.qp.context_size)
        self.reset()

    def _design(self) -> MpcDesign:
        """Design the unconstrained law (here the discrete one on the ZOH model)."""
        settings = self.settings
        return design_discrete(
            self.model.discretise(settings.sample_time), settings.laguerre_pole,
            settings.laguerre_terms, settings.prediction_horizon,
            R=settings.input_rate_weight / settings.output_weight,
            Q=_state_weight(self.model, settings))

    def _sampled_prediction(self):
        """
        Return the plan's future at the samples m = 1 .. Np as (rates, free, forced).

        Delta u(k+i) = rates[i] @ eta for i = 0 .. Np-1 (rates[0] is the move
        applied now) and x_m(k+m) = x_m(k) + free[m-1] @ x + forced[m-1] @ eta;
        the input and rate limits hold on the samples of ``rates``, the state
        limits on those of ``free`` (a subclass may constrain fewer inputs).
        """
        design, n_m = self.design, self.model.n_states
        prediction = discrete_prediction(design.A, design.B, design.A_laguerre, design.L0,
                                         int(design.horizon))
        return (prediction.rates, np.cumsum(prediction.state_free[:, :n_m, :], axis=0),
                np.cumsum(prediction.state_forced[:, :n_m, :], axis=0))

    def reset(self, previous_input: Optional[float] = None) -> None:
        """
        Forget the controller memory.

        :param previous_input: the input currently applied (input unit); the next
            step moves from it (bumpless).  None means: take it from the next
            step's ``applied_input`` argument, else the middle of the input range
            clipped to zero where allowed.
        """
        self._previous_state = None
        self._previous_input = previous_input
        self.qp.forget_active_set()
        self._saturated_errors = []

    def take_memory(self, other: 'Controller', previous_input: Optional[float] = None) -> None:
        """
        Continue from ``other``'s memory (previous state and input): a bumpless hand-over.

        :param previous_input: the input to continue from instead of ``other``'s
            (input unit), e.g. the command a command filter hands back.
        """
        self._previous_state = other._previous_state
        self._previous_input = other._previous_input if previous_input is None \
            else previous_input
        self._saturated_errors = list(other._saturated_errors)
        self.qp.forget_active_set()

    @property
    def previous_input(self) -> Optional[float]:
        """Return the input applied over the last period (None right after a reset)."""
        return self._previous_input

    def augmented_state(self, state: np.ndarray, setpoint: float) -> np.ndarray:
        """Form the MPC state [Delta x_m(k); y(k) - r] from ``state`` and the memory."""
        n_m = state.size
        x = np.empty(n_m + 1)
        np.subtract(state, state if self._previous_state is None else self._previous_state,
                    out=x[:n_m])
        error = state[self.output_index] - setpoint
        if self.wrap_output:
            x[self.output_index] = wrap_angle(x[self.output_index])
            error = wrap_angle(error)
        limit = self.settings.error_max
        x[n_m] = min(max(error, -limit), limit)
        return x

    def step(self, state: Sequence[float], setpoint: float,
             applied_input: Optional[float] = None) -> StepResult:
        """
        Compute the input for the coming control period; never raises on bad numbers.

        :param state: measured model state x_m (model units, model state order).
        :param setpoint: output reference r (output unit).
        :param applied_input: actuator position now, used after a reset for a
            bumpless start (ignored otherwise).
        """
        start = time.perf_counter()
        state = np.array(state, dtype=float)
        limits = self.limits
        if self._previous_input is None:
            self._previous_input = limits.start_input(applied_input)
        u_prev = self._previous_input
        # NaN and inf fail these comparisons too; below 1e100 nothing downstream can overflow.
        # (Python floats: a 4-element numpy reduction costs more than the whole check.)
        if state.shape != (self.model.n_states,) \
                or not all(abs(value) < IMPLAUSIBLE for value in state.tolist()) \
                or not abs(setpoint) < IMPLAUSIBLE:
            return StepResult(u_prev, StepStatus.FALLBACK, solve_time=time.perf_counter() - start,
                              message='non-finite or implausible state or set point: input held')
        context = self._context
        n = state.size + 1
        context[:n] = self.augmented_state(state, setpoint)
        context[n:-1] = state
        context[-1] = u_prev
        qp = self.qp
        moves = qp.step_matrix @ context
        delta_u = moves[0]
        status, active, slack, message = StepStatus.UNCONSTRAINED, 0, 0.0, ''
        margins = moves[1:]
        margins += qp.h0
        if margins.min() < -_FEASIBILITY_TOLERANCE:
            h = qp.h0 + qp.H @ context
            solution = qp.solve(context[:n], h)
            if solution is not None:
                eta, active, slack = solution
                delta_u = qp.first_move @ eta
                status = StepStatus.CONSTRAINED
                if slack > 1e-6:
                    message = f'state limit softened by {slack:.3g}'
            else:
                status = StepStatus.FALLBACK
                solution = qp.solve_input_limited(context[:n], h)
                if solution is None:
                    message = 'QP solver failed: saturated law used'
                else:
                    eta, active = solution
                    delta_u = qp.first_move @ eta
                    message = 'QP with state limits failed: input limits only this step'
        delta_u = min(max(float(delta_u), -limits.rate), limits.rate)
        u = min(max(u_prev + delta_u, limits.lower), limits.upper)
        self._previous_state = state
        self._previous_input = u
        # Pinned: at a limit while the unconstrained law asks for more beyond it.
        at = _LIMIT_TOLERANCE * (limits.upper - limits.lower)
        pinned = ((u >= limits.upper - at and moves[0] > 0.0)
                  or (u <= limits.lower + at and moves[0] < 0.0))
        error = float(state[self.output_index] - setpoint)  # not clipped by error_max
        unreachable = self._track_saturation(
            pinned, abs(wrap_angle(error) if self.wrap_output else error))
        if unreachable and not message:
            message = (f'set point {setpoint:.3g} {self.model.state_units[self.output_index]} '
                       f'not reachable: {self.model.input_name} at its {u:.1f} '
                       f'{self.model.input_unit} limit')
        return StepResult(u, status, active, time.perf_counter() - start, slack, message,
                          unreachable)

    def _track_saturation(self, pinned: bool, error: float) -> bool:
        """Tell whether the input has been pinned at a limit without progress long enough."""
        history = self._saturated_errors
        if not pinned:
            history.clear()
            return False
        history.append(error)
        if len(history) <= UNREACHABLE_PERIODS:
            return False
        del history[0]
        return error > (1.0 - _PROGRESS) * history[0]


def _state_weight(model: LinearModel, settings: MpcSettings) -> Optional[np.ndarray]:
    """Return Q on [Delta x_m; y - r]: the output error plus the increment weights (or None)."""
    if not any(weight for _, weight in settings.increment_weights):
        return None
    n = model.n_states
    Q = np.zeros((n + 1, n + 1))
    Q[n, n] = 1.0
    for name, weight in settings.increment_weights:
        index = model.state_index(name)
        Q[index, index] = weight / settings.output_weight
    return Q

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
What every control law of an axis is given and returns: its limits and its step result.

The Laguerre MPC (:mod:`auv_mpc_ros.core.controller`, :mod:`auv_mpc_ros.core.continuous`)
and the classical autopilot (:mod:`auv_mpc_ros.core.classical`) share them.
"""

from dataclasses import dataclass
import enum
import math
from typing import Optional


@dataclass(frozen=True)
class InputLimits:
    """Input magnitude limits (input unit) and rate limit (input unit per control period)."""

    lower: float
    upper: float
    rate: float

    def __post_init__(self):
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)
                and self.lower < self.upper):
            raise ValueError(f'need finite input limits lower < upper, got {self.lower}, '
                             f'{self.upper}')
        if not self.rate > 0.0:
            raise ValueError(f'input rate limit must be positive, got {self.rate}')

    def start_input(self, applied_input: Optional[float]) -> float:
        """
        Return the input a controller starts from (input unit), for a bumpless start.

        The actuator's ``applied_input`` when it is finite, else 0; clipped to the limits.
        """
        start = applied_input if applied_input is not None and math.isfinite(
            applied_input) else 0.0
        return min(max(start, self.lower), self.upper)


@dataclass(frozen=True)
class StateLimit:
    """
    Soft bounds on one model state over the prediction horizon (state units).

    ``penalty`` weighs the slack that softens the bound, both quadratically and
    linearly (an exact penalty: above the constraint's Lagrange multiplier the
    bound holds whenever it can).  The default makes the bound practically hard;
    a small one lets the controller trade a brief violation for performance
    (e.g. the initial inverse response of depth, a right-half-plane zero).
    ``first_sample`` is the first prediction sample the bound applies to: a state
    the input reaches only through integrators and the actuator lag is fixed for
    the first samples by the present state, and bounding it there only asks the
    QP for a dead-beat correction (large alternating moves) it cannot make.
    """

    state: str
    lower: float = -math.inf
    upper: float = math.inf
    penalty: float = 1e8
    first_sample: int = 1

    def __post_init__(self):
        if math.isnan(self.lower) or math.isnan(self.upper) or not self.lower < self.upper:
            raise ValueError(f'state limit on {self.state!r} needs lower < upper, got '
                             f'{self.lower}, {self.upper}')
        if not self.penalty > 0.0:
            raise ValueError(f'state limit penalty must be positive, got {self.penalty}')
        if not (isinstance(self.first_sample, int) and self.first_sample >= 1):
            raise ValueError(f'state limit first_sample must be an integer >= 1, got '
                             f'{self.first_sample}')


class StepStatus(enum.Enum):
    """How a control step was computed."""

    UNCONSTRAINED = 0
    CONSTRAINED = 1
    FALLBACK = 2


@dataclass(frozen=True)
class StepResult:
    """
    Outcome of one control step.

    ``input`` is the command to hold for one period (input unit), ``active_constraints``
    the number of constraints active at the QP solution, ``solve_time`` the wall time of
    the step (s), ``slack`` the largest state-constraint softening, ``message`` a reason
    for anything unusual (empty when all is well).  ``unreachable`` is True when the
    input has sat at a magnitude limit, wanting more, for
    :data:`~auv_mpc_ros.core.controller.UNREACHABLE_PERIODS` periods while the output
    error did not shrink: the set point cannot be reached with the actuator available
    (``message`` says which limit).
    """

    input: float  # noqa: A003 - the MPC input u, the name used throughout the paper
    status: StepStatus
    active_constraints: int = 0
    solve_time: float = 0.0
    slack: float = 0.0
    message: str = ''
    unreachable: bool = False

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
The failsafe of one axis: when it stops flying the MPC input, and what it commands instead.

In order of precedence: a state older than ``failsafe.stale_periods`` control
periods, more than one state publisher, and (depth) the vehicle outside its
envelope (:mod:`~auv_mpc_ros.core.envelope`) move the axis to its
``failsafe.command`` at the rate limit; a state older than
``failsafe.hold_periods`` periods only holds the last command
(:func:`~auv_mpc_ros.core.state_integrity.freshness` grades the age).  The
controller nodes log and publish these answers; the logic is here so any
headless user answers the same.
"""

import enum
from typing import Mapping, Optional, Sequence, Tuple

from .control_law import StepResult, StepStatus
from .envelope import ENVELOPES
from .state_integrity import Freshness, SlewGuard
from .vehicle import VehicleState


class Failsafe(enum.Enum):
    """Why an axis commands its failsafe instead of the MPC input."""

    STALE = 'stale state'
    ENVELOPE = 'outside the envelope'
    PUBLISHERS = 'more than one state publisher'


class FailsafeMode:
    """
    Whether an axis flies its failsafe, for which reason, and how often it entered it.

    :param axis: ``speed``, ``steering`` or ``depth`` (only depth has an envelope).
    """

    def __init__(self, axis: str):
        """Start under MPC control."""
        self._envelope = ENVELOPES.get(axis)
        #: Why the axis commands its failsafe now (None: under MPC control).
        self.active: Optional[Failsafe] = None
        #: Entries into the failsafe since the start (a change of reason is not one).
        self.entries = 0

    def reason(self, params: Mapping, grade: Freshness, age: float, state: VehicleState,
               publisher_problems: Sequence[str]) -> Tuple[Optional[Failsafe], str]:
        """
        Return the failsafe the axis must fly now and why, or (None, '').

        :param params: the axis' flat parameters (``failsafe.*``, ``envelope.*``,
            ``control_period``).
        :param grade: the freshness of the state, ``age`` s old.
        :param publisher_problems: what is wrong with the state topics' publishers.
        """
        if grade is Freshness.FAILSAFE:
            stale_after = params['failsafe.stale_periods'] * params['control_period']
            return Failsafe.STALE, (f'no valid state for {age:.2f} s (more than '
                                    f'{stale_after:.2f} s)')
        if publisher_problems:
            return Failsafe.PUBLISHERS, '; '.join(publisher_problems)
        if self._envelope is not None:
            reason = self._envelope(params, state, self.active is not None)
            if reason:
                return Failsafe.ENVELOPE, reason
        return None, ''

    def enter(self, failsafe: Failsafe) -> bool:
        """Fly ``failsafe``; return whether that is news (an entry or a new reason)."""
        if failsafe is self.active:
            return False
        self.entries += self.active is None
        self.active = failsafe
        return True

    def leave(self) -> Failsafe:
        """Return to MPC control; return the failsafe left."""
        left, self.active = self.active, None
        return left


def failsafe_command(params: Mapping, guard: SlewGuard, actuator: float,
                     reason: str) -> StepResult:
    """
    Move toward ``failsafe.command`` at the rate limit (status FALLBACK).

    :param guard: the slew guard of the published commands (it records the command).
    :param actuator: the actuator position (input unit), the reference of a first command.
    """
    command = guard.limit(params['failsafe.command'], actuator)
    return StepResult(command, StepStatus.FALLBACK, message=f'failsafe: {reason}')


def hold_command(params: Mapping, guard: SlewGuard, actuator: float, age: float) -> StepResult:
    """
    Hold the last command published (the actuator if none) on a state ``age`` s old.

    :param guard: the slew guard of the published commands.
    :param actuator: the actuator position (input unit).
    """
    held = guard.last if guard.last is not None else actuator
    command = guard.limit(held, actuator)
    hold_after = params['failsafe.hold_periods'] * params['control_period']
    message = (f'holding the last command: no valid state for {age:.2f} s (more than '
               f'{hold_after:.2f} s)')
    return StepResult(command, StepStatus.FALLBACK, message=message)

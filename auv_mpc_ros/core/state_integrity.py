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
Can a state be trusted?  Plausibility, stamp order, freshness and the command slew guard.

The decisions an autopilot takes about the state stream before it flies on
it, with no ROS in sight, so that the nodes and any headless user agree:

- :class:`PlausibilityBounds`: a finite state a vehicle cannot be in (1e6 m/s,
  1000 rad of fin) is rejected like a NaN one.
- :class:`StampGate`: late duplicates and out-of-order stamps are dropped;
  stamps ahead of the receiver's clock are rejected; a backward jump only
  counts as a restarted plant once it persists, and resets are rate-limited.
- :func:`freshness`: the graded answer to a stale state (fly, hold the last
  command, failsafe).
- :class:`SlewGuard`: the input rate limit on every command that goes out,
  failsafe entry and exit included.

Times are integer nanoseconds where they are stamps, seconds elsewhere.
"""

from dataclasses import dataclass, fields
import enum
import math
from typing import Mapping, Optional, Tuple

from .config import require_params
from .vehicle import VehicleState

#: Nanoseconds per second: ROS stamps and clocks count integer nanoseconds.
NANOSECONDS = 1_000_000_000


@dataclass(frozen=True)
class PlausibilityBounds:
    """
    The envelope of states a vehicle can physically report (SI units, radians).

    :param position_max: largest |north|, |east| (m) from the origin.
    :param depth_min: shallowest depth (m, negative = above the surface).
    :param depth_max: deepest depth (m).
    :param speed_max: largest |u| surge speed (m/s).
    :param cross_speed_max: largest |v|, |w| sway and heave speed (m/s).
    :param rate_max: largest |p|, |q|, |r| body rate (rad/s).
    :param fin_max: largest |rudder|, |stern_plane| fin position (rad).
    :param thrust_min: lowest propeller thrust (N).
    :param thrust_max: highest propeller thrust (N).
    """

    position_max: float
    depth_min: float
    depth_max: float
    speed_max: float
    cross_speed_max: float
    rate_max: float
    fin_max: float
    thrust_min: float
    thrust_max: float

    def __post_init__(self):
        """Check that the bounds are numbers that admit the state at rest at the origin."""
        for field in fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise ValueError(f'plausibility.{field.name} must be a finite number, '
                                 f'got {value!r}')
        for name, (low, high) in self.intervals().items():
            if not low <= 0.0 <= high or not low < high:
                raise ValueError(f'plausibility bounds of {name} must contain 0 and not be '
                                 f'empty, got [{low}, {high}]')

    @classmethod
    def from_params(cls, params: Mapping) -> 'PlausibilityBounds':
        """Read the ``plausibility.*`` parameters; ValueError naming a missing one."""
        names = [field.name for field in fields(cls)]
        require_params(params, [f'plausibility.{name}' for name in names])
        return cls(**{name: params[f'plausibility.{name}'] for name in names})

    def intervals(self) -> Mapping[str, Tuple[float, float]]:
        """Return the accepted [low, high] of each VehicleState field that is bounded."""
        position = (-self.position_max, self.position_max)
        cross = (-self.cross_speed_max, self.cross_speed_max)
        rate = (-self.rate_max, self.rate_max)
        fin = (-self.fin_max, self.fin_max)
        return {'north': position, 'east': position, 'down': (self.depth_min, self.depth_max),
                'u': (-self.speed_max, self.speed_max), 'v': cross, 'w': cross,
                'p': rate, 'q': rate, 'r': rate, 'rudder': fin, 'stern_plane': fin,
                'thrust': (self.thrust_min, self.thrust_max)}

    def violation(self, state: VehicleState) -> str:
        """Say which field of ``state`` is implausible ('' when every field is plausible)."""
        for name, (low, high) in self.intervals().items():
            value = getattr(state, name)
            if not low <= value <= high:  # NaN fails too
                return f'{name} = {value:.6g} outside the plausible [{low:g}, {high:g}]'
        return ''


class Verdict(enum.Enum):
    """What :meth:`StampGate.admit` says of a stamp."""

    ACCEPT = 'newer than any before'
    RESTART = 'a restarted plant: accepted, the controller starts over'
    DUPLICATE = 'the same stamp as the newest state'
    OUT_OF_ORDER = 'older than the newest state'
    FUTURE = 'ahead of the receiver clock'

    @property
    def accepted(self) -> bool:
        """Tell whether the state of this stamp is to be used."""
        return self in (Verdict.ACCEPT, Verdict.RESTART)


@dataclass(frozen=True)
class StampRules:
    """
    How :class:`StampGate` judges stamps.

    :param future_tolerance: seconds a stamp may lead the receiver clock (clock skew);
        ``math.inf`` disables the check (stamps not on the receiver's clock).
    :param restart_jump: smallest backward jump (s) that may be a restarted plant.
    :param restart_messages: consecutive states on the earlier timeline, with none
        from the old one in between, that confirm the restart ...
    :param restart_persistence: ... over at least this time (s, steady clock): a
        burst of late copies is not a timeline.
    :param reset_interval: least time (s, steady clock) between two resets.
    """

    future_tolerance: float
    restart_jump: float
    restart_messages: int
    restart_persistence: float
    reset_interval: float

    def __post_init__(self):
        """Check the ranges; ValueError naming the parameter."""
        for name in ('future_tolerance', 'restart_jump', 'restart_persistence',
                     'reset_interval'):
            value = getattr(self, name)
            if not value >= 0.0:
                raise ValueError(f'state_integrity.{name} must be >= 0, got {value!r}')
        if not (isinstance(self.restart_messages, int) and self.restart_messages >= 1):
            raise ValueError('state_integrity.restart_messages must be an integer >= 1, '
                             f'got {self.restart_messages!r}')

    @classmethod
    def from_params(cls, params: Mapping, stamps_on_receiver_clock: bool = True) -> 'StampRules':
        """
        Read the ``state_integrity.*`` parameters.

        :param stamps_on_receiver_clock: False when the stamps are not on the receiver's
            clock (a lockstep controller: sim-time stamps, wall clock), so no future check.
        """
        names = [field.name for field in fields(cls)]
        require_params(params, [f'state_integrity.{name}' for name in names])
        values = {name: params[f'state_integrity.{name}'] for name in names}
        if not stamps_on_receiver_clock:
            cls(**values)  # checked all the same
            values['future_tolerance'] = math.inf
        return cls(**values)


class StampGate:
    """
    Admit the stamps of one state stream in order; tell a restarted plant from a replay.

    A stamp newer than the newest is accepted; the newest again is a duplicate;
    an older one is out of order and dropped, unless it lies at least
    ``restart_jump`` back and a run of ``restart_messages`` such states keeps
    coming (non-decreasing, with none of the old timeline in between) for at
    least ``restart_persistence``: that earlier timeline is a restarted plant, accepted as
    :attr:`Verdict.RESTART` at most once per ``reset_interval``.  A late copy of
    a live stream interleaves with it and never persists.

    :param rules: the thresholds.
    """

    def __init__(self, rules: StampRules):
        """Start with no stamp seen and no reset done."""
        self.rules = rules
        #: Newest accepted stamp (ns), None before the first.
        self.newest: Optional[int] = None
        self._candidate: Optional[int] = None
        self._candidate_count = 0
        self._candidate_since = 0.0
        self._last_reset: Optional[float] = None

    def admit(self, stamp: int, now: int, steady: float) -> Verdict:
        """
        Judge the state stamped ``stamp`` (ns) arriving at ``now`` (ns, receiver clock).

        :param steady: steady-clock seconds now (the reset rate limit).
        """
        rules = self.rules
        if stamp - now > rules.future_tolerance * NANOSECONDS:
            return Verdict.FUTURE
        newest = self.newest
        if newest is None or stamp > newest:
            self.newest = stamp
            self._candidate, self._candidate_count = None, 0
            return Verdict.ACCEPT
        if stamp == newest:
            self._candidate, self._candidate_count = None, 0  # the old timeline lives
            return Verdict.DUPLICATE
        if newest - stamp < rules.restart_jump * NANOSECONDS:
            return Verdict.OUT_OF_ORDER
        if self._candidate is None or stamp < self._candidate:
            self._candidate_count, self._candidate_since = 0, steady
        self._candidate = stamp
        self._candidate_count += 1
        if self._candidate_count >= rules.restart_messages and self.reset_allowed(steady) \
                and steady - self._candidate_since >= rules.restart_persistence:
            self.restarted(stamp, steady)
            return Verdict.RESTART
        return Verdict.OUT_OF_ORDER

    def reset_allowed(self, steady: float) -> bool:
        """Tell whether a reset at ``steady`` s respects the ``reset_interval`` rate limit."""
        return self._last_reset is None or steady - self._last_reset >= self.rules.reset_interval

    def restarted(self, stamp: Optional[int], steady: float) -> None:
        """Record a reset at ``steady`` s; the stream starts over from ``stamp`` (None: any)."""
        self.newest = stamp
        self._candidate, self._candidate_count = None, 0
        self._last_reset = steady


class Freshness(enum.Enum):
    """The graded answer to the age of the newest valid state."""

    FRESH = 'fly on it'
    HOLD = 'hold the last command'
    FAILSAFE = 'command the failsafe'


def freshness(age: float, period: float, hold_periods: float, stale_periods: float) -> Freshness:
    """
    Grade a state ``age`` (s): fresh up to ``hold_periods`` control ``period`` s, then hold.

    Beyond ``stale_periods`` periods the failsafe (a scheduling stall shorter than
    that only holds the last command).
    """
    if not 0.0 < hold_periods <= stale_periods:
        raise ValueError(f'need 0 < failsafe.hold_periods <= failsafe.stale_periods, got '
                         f'{hold_periods} and {stale_periods}')
    if age > stale_periods * period:
        return Freshness.FAILSAFE
    if age > hold_periods * period:
        return Freshness.HOLD
    return Freshness.FRESH


class SlewGuard:
    """
    The last line before a command is published: within [low, high], at most ``rate`` per period.

    The reference is the last command published, or the actuator position after
    :meth:`reset`.  A command within the rate limit (up to float rounding) goes
    out unchanged, bit for bit.

    :param low: lowest command (input unit).
    :param high: highest command.
    :param rate: largest change between two commands.
    """

    def __init__(self, low: float, high: float, rate: float):
        """Start with no command published."""
        if not (low < high and rate > 0.0):
            raise ValueError(f'need low < high and rate > 0, got {low}, {high}, {rate}')
        self.low, self.high, self.rate = low, high, rate
        #: Last command published (None: none yet, or reset).
        self.last: Optional[float] = None

    def reset(self, reference: Optional[float] = None) -> None:
        """Take ``reference`` (an actuator position, or None) as the last command."""
        self.last = reference

    def limit(self, command: float, actuator: float) -> float:
        """
        Return ``command`` moved within the limits; it becomes the last command.

        :param actuator: actuator position, the reference when no command was published.
        """
        reference = self.last
        if reference is None:
            reference = min(max(actuator, self.low), self.high)
        tolerance = self.rate * (1.0 + 1e-9)
        if not abs(command - reference) <= tolerance:  # NaN is held as well
            step = self.rate if command > reference else -self.rate
            command = reference if math.isnan(command) else reference + step
        command = min(max(command, self.low), self.high)
        self.last = command
        return command

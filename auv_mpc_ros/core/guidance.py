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
Path following of straight legs with adaptive line-of-sight (ALOS) guidance.

Fossen, "An adaptive line-of-sight (ALOS) guidance law for path following of
aircraft and marine craft", IEEE TCST 31(6), 2023.  On a leg from waypoint
p_i to p_(i+1) with path-tangential (compass) angle pi_h, the vehicle at
(north, east) has along-track distance s and cross-track error e (positive
to starboard of the path, looking along it)::

    [s, e] = R(pi_h)^T [north - n_i, east - e_i]
    psi_d  = pi_h - beta_hat - atan(e / Delta)                 (heading set point)
    d beta_hat / dt = gamma * Delta / sqrt(Delta^2 + e^2) * e   (crab-angle adaptation)

with lookahead distance Delta (m) and adaptation gain gamma (rad/(m s)).  In a
constant current whose component across the path is c (m/s, to starboard) a
vehicle flying at speed U through the water must crab by
beta = asin(c / U) (:func:`crab_equilibrium`); plain LOS (beta_hat = 0) then
settles at the offset e = Delta tan(beta) (:func:`los_offset`), ALOS at e = 0
with beta_hat = beta.  Angles are compass angles (rad, clockwise from north);
positions NED (m), depth positive down.  See docs/guidance.md.
"""

from dataclasses import dataclass
import enum
import math
from typing import Optional, Sequence, Tuple

from .frames import wrap_angle
from .vehicle import Setpoints

#: Largest |sin(crab)| a current estimate may imply (the vehicle must make way against it).
_MAX_CROSS_RATIO = 0.9


class LosLaw(enum.Enum):
    """Line-of-sight law: adaptive (current-compensating) or plain (for comparison)."""

    ALOS = 'alos'
    LOS = 'los'


@dataclass(frozen=True)
class Waypoint:
    """A path point: north, east (m, local NED), depth (m, down) and speed (m/s) from it on."""

    north: float
    east: float
    depth: float
    speed: float

    def __post_init__(self):
        values = (self.north, self.east, self.depth, self.speed)
        if not all(math.isfinite(value) for value in values):
            raise ValueError(f'waypoint values must be finite, got {self}')


@dataclass(frozen=True)
class GuidanceSettings:
    """
    Tuning of the path follower.

    :param law: :class:`LosLaw` (ALOS, or plain LOS without the crab estimate).
    :param lookahead: LOS lookahead distance Delta (m).
    :param adaptation_gain: ALOS gain gamma (rad per m per s).
    :param switch_distance: a leg ends when the along-track distance left is below this (m).
    :param dive_angle: steepest flight-path angle of a depth ramp (rad), below the pitch limit.
    :param max_crab: bound of the crab-angle estimate (rad), a projection.
    :param capture_distance: the crab adapts on a leg only once the cross-track
        error has come within this (m): no wind-up in the turn onto a leg.
    :param period: guidance period h (s), the autopilots' control period.
    """

    law: LosLaw = LosLaw.ALOS
    lookahead: float = 10.0
    adaptation_gain: float = 0.008
    switch_distance: float = 10.0
    dive_angle: float = 0.2
    max_crab: float = 0.6
    capture_distance: float = 2.0
    period: float = 0.2

    def __post_init__(self):
        if not isinstance(self.law, LosLaw):
            raise ValueError(f'law must be a LosLaw, got {self.law!r}')
        positive = {'lookahead': self.lookahead, 'period': self.period,
                    'max_crab': self.max_crab, 'capture_distance': self.capture_distance}
        for name, value in positive.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} must be positive, got {value}')
        for name in ('adaptation_gain', 'switch_distance'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name} must be >= 0, got {value}')
        if not 0.0 < self.dive_angle < 0.5 * math.pi:
            raise ValueError(f'dive_angle must lie in (0, pi/2) rad, got {self.dive_angle}')
        if self.max_crab >= 0.5 * math.pi:
            raise ValueError(f'max_crab must be below pi/2 rad, got {self.max_crab}')


def path_angle(start: Waypoint, end: Waypoint) -> float:
    """Return the path-tangential compass angle (rad) of the leg ``start`` -> ``end``."""
    return math.atan2(end.east - start.east, end.north - start.north)


def track_errors(north: float, east: float, start: Waypoint,
                 angle: float) -> Tuple[float, float]:
    """
    Return (along-track s, cross-track e) in m of a position relative to a leg.

    :param north: vehicle north (m).
    :param east: vehicle east (m).
    :param start: the leg's first waypoint.
    :param angle: the leg's path-tangential compass angle (rad).
    :return: s along the leg from ``start``, e positive to starboard of the leg.
    """
    dn, de = north - start.north, east - start.east
    cos, sin = math.cos(angle), math.sin(angle)
    return cos * dn + sin * de, -sin * dn + cos * de


def los_heading(angle: float, cross_track: float, lookahead: float, crab: float = 0.0) -> float:
    """
    Return the LOS heading set point pi_h - crab - atan(e / Delta), wrapped (rad).

    :param angle: path-tangential angle pi_h (rad).
    :param cross_track: cross-track error e (m, to starboard).
    :param lookahead: Delta (m), > 0.
    :param crab: crab-angle estimate beta_hat (rad); 0 for plain LOS.
    """
    if not lookahead > 0.0:
        raise ValueError(f'lookahead must be positive, got {lookahead}')
    return wrap_angle(angle - crab - math.atan(cross_track / lookahead))


def crab_rate(cross_track: float, lookahead: float, gain: float) -> float:
    """Return the ALOS adaptation d beta_hat / dt = gamma Delta e / sqrt(Delta^2 + e^2) (rad/s)."""
    return gain * lookahead * cross_track / math.hypot(lookahead, cross_track)


def cross_current(current_north: float, current_east: float, angle: float) -> float:
    """Return the current component across a path of angle ``angle`` (m/s, to starboard)."""
    return -math.sin(angle) * current_north + math.cos(angle) * current_east


def crab_equilibrium(cross_current_speed: float, speed: float) -> float:
    """
    Return the crab angle asin(c / U) (rad) that cancels a cross current c at speed U.

    ValueError unless |c| < U (the vehicle cannot hold its line otherwise).
    """
    if not (speed > 0.0 and abs(cross_current_speed) < speed):
        raise ValueError(f'a cross current of {cross_current_speed} m/s cannot be crabbed '
                         f'out at {speed} m/s')
    return math.asin(cross_current_speed / speed)


def los_offset(cross_current_speed: float, speed: float, lookahead: float) -> float:
    """Return the steady cross-track error (m) of plain LOS in a cross current: Delta tan(beta)."""
    return lookahead * math.tan(crab_equilibrium(cross_current_speed, speed))


def ramped_depth(along: float, start_depth: float, end_depth: float, dive_angle: float) -> float:
    """
    Return the depth set point (m) a distance ``along`` (m) into a leg.

    The set point leaves ``start_depth`` at the leg's start and moves towards
    ``end_depth`` with slope tan(dive_angle) per metre along track, then holds it.
    """
    limit = max(along, 0.0) * math.tan(dive_angle)
    change = end_depth - start_depth
    return start_depth + math.copysign(min(abs(change), limit), change)


@dataclass(frozen=True)
class Leg:
    """
    One straight leg: its waypoints, path angle (rad), length (m), depth ramp (m) and speed.

    ``start_depth`` is the depth the ramp starts from (the depth the previous leg
    reached), ``end_depth`` the depth it aims for; ``speed`` (m/s) is flown on it.
    """

    start: Waypoint
    end: Waypoint
    angle: float
    length: float
    start_depth: float
    end_depth: float
    speed: float

    def depth_reached(self, dive_angle: float) -> float:
        """Return the depth set point at the leg's end (m)."""
        return ramped_depth(self.length, self.start_depth, self.end_depth, dive_angle)


def build_legs(waypoints: Sequence[Waypoint], dive_angle: float,
               start_depth: Optional[float] = None, min_length: float = 1.0) -> Tuple[Leg, ...]:
    """
    Turn waypoints into legs; leg i is flown at ``waypoints[i].speed``.

    A depth change too steep for ``dive_angle`` carries on into the next leg.

    :param waypoints: at least two, consecutive ones at least ``min_length`` apart.
    :param dive_angle: steepest flight-path angle of the depth ramps (rad).
    :param start_depth: depth (m) the first ramp starts from (default: the first waypoint's).
    :param min_length: shortest accepted leg (m).
    """
    if len(waypoints) < 2:
        raise ValueError(f'a path needs at least two waypoints, got {len(waypoints)}')
    depth = waypoints[0].depth if start_depth is None else float(start_depth)
    legs = []
    for index, (start, end) in enumerate(zip(waypoints, waypoints[1:])):
        length = math.hypot(end.north - start.north, end.east - start.east)
        if not length >= min_length:
            raise ValueError(f'waypoints {index} and {index + 1} are {length:.3g} m apart '
                             f'(duplicates?); legs must be at least {min_length} m long')
        leg = Leg(start, end, path_angle(start, end), length, depth, end.depth, start.speed)
        depth = leg.depth_reached(dive_angle)
        legs.append(leg)
    return tuple(legs)


@dataclass(frozen=True)
class GuidanceOutput:
    """
    One guidance step: set points and progress.

    ``leg`` is the index of the leg flown, ``along_track`` and ``cross_track``
    (m) the position relative to it, ``crab`` the crab-angle estimate (rad),
    ``complete`` True once the last leg's end has been passed (the vehicle
    then keeps following the last leg's extension).
    """

    setpoints: Setpoints
    leg: int
    along_track: float
    cross_track: float
    crab: float
    complete: bool


class PathFollower:
    """
    Steps the LOS law along a sequence of legs at the guidance period.

    The crab estimate is handed over at each leg switch through a horizontal
    current estimate: the current across the old leg implied by beta_hat
    replaces that component of the estimate, the component along the old leg
    is kept, and the new leg starts from the crab that estimate implies.  So a
    lawnmower's return line starts with the opposite crab, a transit leg with
    what the earlier lines taught about the current along them.  The depth set
    point is continuous too: each leg's ramp starts from the set point at the
    switch, measured along the new leg from where the vehicle switched.

    :param legs: the legs to fly (see :func:`build_legs`).
    :param settings: law and tuning.
    """

    def __init__(self, legs: Sequence[Leg], settings: GuidanceSettings = GuidanceSettings()):
        """Start on the first leg with no crab and no current estimate."""
        if not legs:
            raise ValueError('a path follower needs at least one leg')
        self.settings = settings
        self.legs = tuple(legs)
        self.leg = 0
        self.crab = 0.0
        #: Horizontal current estimate (north, east) in m/s, from the crab estimates.
        self.current = (0.0, 0.0)
        self.complete = False
        #: The cross-track error of the leg flown has come within capture_distance.
        self.captured = False
        #: Depth set point of the last step (m; None before the first).
        self.depth_setpoint: Optional[float] = None
        self._ramp = (self.legs[0].start_depth, 0.0)  # (start depth m, along-track origin m)

    def replace_legs(self, legs: Sequence[Leg]) -> None:
        """Fly ``legs`` from now on, keeping the current estimate (bumpless crab hand-over)."""
        if not legs:
            raise ValueError('a path follower needs at least one leg')
        self._store_current()
        self.legs = tuple(legs)
        self.leg = 0
        self.complete = False
        self.captured = False
        self.crab = self._crab_from_current()
        self._ramp = (self.legs[0].start_depth, 0.0)

    def _store_current(self) -> None:
        leg = self.legs[self.leg]
        if self.settings.law is not LosLaw.ALOS:
            return
        cos, sin = math.cos(leg.angle), math.sin(leg.angle)
        along = cos * self.current[0] + sin * self.current[1]
        across = leg.speed * math.sin(self.crab)
        self.current = (cos * along - sin * across, sin * along + cos * across)

    def _crab_from_current(self) -> float:
        if self.settings.law is not LosLaw.ALOS:
            return 0.0
        leg = self.legs[self.leg]
        ratio = cross_current(*self.current, leg.angle) / leg.speed if leg.speed > 0.0 else 0.0
        crab = math.asin(min(max(ratio, -_MAX_CROSS_RATIO), _MAX_CROSS_RATIO))
        return min(max(crab, -self.settings.max_crab), self.settings.max_crab)

    def _switch_if_due(self, north: float, east: float) -> Tuple[float, float]:
        settings = self.settings
        along, cross = track_errors(north, east, self.legs[self.leg].start,
                                    self.legs[self.leg].angle)
        while True:
            leg = self.legs[self.leg]
            last = self.leg + 1 == len(self.legs)
            left = leg.length - along
            if last:
                self.complete = self.complete or left <= 0.0
                return along, cross
            if left > settings.switch_distance:
                return along, cross
            self._store_current()
            depth = self._ramped_depth(along)
            self.leg += 1
            self.captured = False
            self.crab = self._crab_from_current()
            leg = self.legs[self.leg]
            along, cross = track_errors(north, east, leg.start, leg.angle)
            self._ramp = (depth, along)

    def _ramped_depth(self, along: float) -> float:
        leg = self.legs[self.leg]
        start, origin = self._ramp
        return ramped_depth(along - origin, start, leg.end_depth, self.settings.dive_angle)

    def step(self, north: float, east: float) -> GuidanceOutput:
        """
        Return the set points for the vehicle at (``north``, ``east``) (m) and advance h.

        Switches leg first (when the along-track distance left is below
        ``switch_distance``), then computes the heading, the ramped depth and
        the speed of the leg, then integrates the crab estimate over one period
        (once the leg is captured).
        """
        if not (math.isfinite(north) and math.isfinite(east)):
            raise ValueError(f'position must be finite, got ({north}, {east})')
        settings = self.settings
        along, cross = self._switch_if_due(north, east)
        leg = self.legs[self.leg]
        heading = los_heading(leg.angle, cross, settings.lookahead, self.crab)
        depth = self._ramped_depth(along)
        self.depth_setpoint = depth
        output = GuidanceOutput(Setpoints(leg.speed, heading, depth), self.leg, along, cross,
                                self.crab, self.complete)
        self.captured = self.captured or abs(cross) <= settings.capture_distance
        if settings.law is LosLaw.ALOS and self.captured:
            crab = self.crab + settings.period * crab_rate(cross, settings.lookahead,
                                                           settings.adaptation_gain)
            self.crab = min(max(crab, -settings.max_crab), settings.max_crab)
        return output

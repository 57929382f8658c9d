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
Per-leg metrics of a mission: cross-track error, time, path length, turns.

A leg is flown from the instant the guidance switches onto it to the instant
it switches off.  The cross-track error (true position, m) counts after the
first :data:`LINE_SETTLE_TIME` s of the leg (the turn onto it); the overshoot
is how far the vehicle passes beyond the leg during that turn, on the side
opposite to where it came from; the turn is the heading swept meanwhile, a
loop a sweep more than 90 deg beyond the course change.
"""

from dataclasses import asdict, dataclass
import math
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from .frames import wrap_angle
from .guidance import Leg, track_errors

#: Seconds at the start of each leg left out of its cross-track statistics (the turn).
LINE_SETTLE_TIME = 30.0
#: Extra heading sweep (rad) beyond the course change that counts as a loop.
LOOP_MARGIN = 0.5 * math.pi


@dataclass(frozen=True)
class LegMetrics:
    """
    Figures of one leg (SI units; None where the leg was too short or never flown).

    ``leg`` indexes the mission's legs (-1: the run-in leg to the first
    waypoint); ``line`` tells whether it is a survey line.
    """

    leg: int
    line: bool
    start_time: Optional[float]
    time: Optional[float]
    length: float
    path_length: Optional[float]
    cross_track_rms: Optional[float]
    cross_track_max: Optional[float]
    overshoot: Optional[float]
    turn: Optional[float]
    loop: Optional[bool]
    completed: bool

    def to_dict(self) -> Dict[str, Any]:
        """Return the figures as a JSON-ready map."""
        return asdict(self)


def _optional(value) -> Optional[float]:
    return None if value is None else float(value)


def leg_metrics(time: np.ndarray, north: np.ndarray, east: np.ndarray, yaw: np.ndarray,
                leg_index: np.ndarray, legs: Sequence[Leg], lines: Sequence[int],
                run_in: int = 0, settle_time: float = LINE_SETTLE_TIME) -> List[LegMetrics]:
    """
    Compute the :class:`LegMetrics` of every leg of a flown mission.

    :param time: instants (s), uniformly spaced.
    :param north: true north (m) at each instant.
    :param east: true east (m).
    :param yaw: true heading (rad).
    :param leg_index: the leg the guidance flew at each instant (index into ``legs``;
        ``len(legs)`` once the mission is complete).
    :param legs: the legs flown (a run-in leg first if ``run_in``).
    :param lines: mission leg indices that are survey lines.
    :param run_in: 1 when ``legs`` starts with a run-in leg, else 0.
    :param settle_time: seconds left out at each leg's start (s).
    """
    if not (time.shape == north.shape == east.shape == yaw.shape == leg_index.shape):
        raise ValueError('time, north, east, yaw and leg_index need one value per instant')
    if not settle_time >= 0.0:
        raise ValueError(f'settle_time must be >= 0, got {settle_time}')
    heading = np.unwrap(yaw)
    step = np.hypot(np.diff(north), np.diff(east))
    results = []
    for index, leg in enumerate(legs):
        mission_leg = index - run_in
        flown = np.flatnonzero(leg_index == index)
        previous = legs[index - 1].angle if index > 0 else leg.angle
        entry = {'leg': mission_leg, 'line': mission_leg in lines, 'length': leg.length,
                 'completed': bool(np.any(leg_index > index))}
        if flown.size == 0:
            results.append(LegMetrics(start_time=None, time=None, path_length=None,
                                      cross_track_rms=None, cross_track_max=None,
                                      overshoot=None, turn=None, loop=None, **entry))
            continue
        first, last = flown[0], flown[-1]
        cross = np.array([track_errors(n, e, leg.start, leg.angle)[1]
                          for n, e in zip(north[first:last + 1], east[first:last + 1])])
        elapsed = time[first:last + 1] - time[first]
        settled = cross[elapsed >= settle_time]
        turning = elapsed < settle_time
        side = math.copysign(1.0, cross[0])
        sweep = np.abs(heading[first:last + 1][turning] - heading[first])
        turn = float(sweep.max())
        results.append(LegMetrics(
            start_time=float(time[first]), time=float(time[last] - time[first]),
            path_length=float(step[first:last].sum()),
            cross_track_rms=_optional(np.sqrt(np.mean(settled ** 2)) if settled.size else None),
            cross_track_max=_optional(np.abs(settled).max() if settled.size else None),
            overshoot=float(max(0.0, (-side * cross[turning]).max())), turn=turn,
            loop=turn > abs(wrap_angle(leg.angle - previous)) + LOOP_MARGIN, **entry))
    return results


def line_summary(metrics: Sequence[LegMetrics]) -> Dict[str, Any]:
    """
    Worst figures over the survey lines: cross-track RMS and max, overshoot, loops.

    None where no line has the figure (e.g. every line shorter than the settle time).
    """
    lines = [m for m in metrics if m.line]

    def worst(name: str) -> Optional[float]:
        values = [getattr(m, name) for m in lines if getattr(m, name) is not None]
        return max(values) if values else None

    return {'lines': len(lines), 'lines_completed': sum(m.completed for m in lines),
            'cross_track_rms': worst('cross_track_rms'),
            'cross_track_max': worst('cross_track_max'), 'overshoot': worst('overshoot'),
            'loops': sum(bool(m.loop) for m in metrics)}

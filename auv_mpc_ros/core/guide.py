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
The guide: a path to fly, checked against the autopilots' ranges, from the params file.

:class:`Guide` starts and replaces paths from where the vehicle is;
:func:`make_guide` builds it from the ``guidance`` section of
``config/auv_mpc.yaml`` (the tuning) and the controllers' ``setpoint.*``
ranges.  The headless simulator and the ROS guidance node both fly through it.
"""

import math
from typing import Any, Mapping, Optional, Sequence, Tuple

from .autopilot import node_name
from .guidance import (build_legs, GuidanceOutput, GuidanceSettings, LosLaw, PathFollower,
                       Waypoint)
from .setpoint_range import setpoint_ranges

#: Params-file section (and ROS node name) of the guidance.
GUIDANCE_NODE = 'guidance'


def guidance_settings(params: Mapping[str, Mapping[str, Any]],
                      law: Optional[LosLaw] = None) -> GuidanceSettings:
    """
    Build the guidance tuning of a params file (``guidance`` section).

    :param params: :func:`~auv_mpc_ros.core.config.load_params` output.
    :param law: overrides ``guidance.law``.
    ValueError naming the parameter; the dive angle must stay below the
    depth controller's ``limits.pitch_max``.
    """
    section = params[GUIDANCE_NODE]
    try:
        law = LosLaw(section['law']) if law is None else law
    except ValueError:
        laws = [member.value for member in LosLaw]
        raise ValueError(f"guidance parameter 'law' must be one of {laws}, got "
                         f"{section['law']!r}") from None
    names = ('lookahead', 'adaptation_gain', 'switch_distance', 'dive_angle', 'max_crab',
             'capture_distance')
    try:
        settings = GuidanceSettings(law=law, period=float(section['control_period']),
                                    **{name: float(section[name]) for name in names})
    except (TypeError, ValueError) as error:
        raise ValueError(f'guidance parameters: {error}') from None
    pitch_max = params[node_name('depth')]['limits.pitch_max']
    if not settings.dive_angle < pitch_max:
        raise ValueError(f"guidance parameter 'dive_angle' ({settings.dive_angle} rad) must be "
                         f"below the depth controller's limits.pitch_max ({pitch_max} rad)")
    return settings


def check_waypoints(waypoints: Sequence[Waypoint], depth_range: Tuple[float, float],
                    speed_range: Tuple[float, float]) -> None:
    """
    Raise ValueError naming the first waypoint whose depth or speed is out of range.

    :param depth_range: (shallowest, deepest) accepted depth (m), the depth set-point range.
    :param speed_range: (lowest, highest) accepted speed (m/s), exclusive of a zero speed.
    """
    for index, point in enumerate(waypoints):
        if not depth_range[0] <= point.depth <= depth_range[1]:
            raise ValueError(f'waypoint {index}: depth {point.depth} m outside '
                             f'[{depth_range[0]}, {depth_range[1]}] m')
        if not (speed_range[0] <= point.speed <= speed_range[1] and point.speed > 0.0):
            raise ValueError(f'waypoint {index}: speed {point.speed} m/s outside '
                             f'({max(speed_range[0], 0.0)}, {speed_range[1]}] m/s')


class Guide:
    """
    The guidance of a vehicle: a path to fly, started and replaced from where the vehicle is.

    :meth:`set_path` validates a path (kept for the next step; the previous
    one stays on a ValueError); the next :meth:`step` starts it from the
    vehicle's position: a run-in leg from there to the first waypoint when it
    is more than ``switch_distance`` away, the depth ramp starting at the
    depth set point flown (the vehicle's depth for a first path), the crab
    estimate carried over.  Both the headless
    simulator and the ROS guidance node fly a mission through this class.

    :param settings: law and tuning.
    :param depth_range: accepted waypoint depths (m).
    :param speed_range: accepted waypoint speeds (m/s).
    """

    def __init__(self, settings: GuidanceSettings, depth_range: Tuple[float, float],
                 speed_range: Tuple[float, float]):
        """Start with no path."""
        self.settings = settings
        self.depth_range = depth_range
        self.speed_range = speed_range
        self.follower: Optional[PathFollower] = None
        #: Legs prepended to the path flown (1 after a run-in leg, else 0).
        self.run_in = 0
        self._pending: Optional[Tuple[Waypoint, ...]] = None

    def set_path(self, waypoints: Sequence[Waypoint]) -> None:
        """Accept ``waypoints`` as the path to fly from the next step; ValueError if invalid."""
        waypoints = tuple(waypoints)
        check_waypoints(waypoints, self.depth_range, self.speed_range)
        build_legs(waypoints, self.settings.dive_angle)  # rejects duplicates, single points
        self._pending = waypoints

    @property
    def has_path(self) -> bool:
        """Tell whether a path is being flown or waits for the next step."""
        return self.follower is not None or self._pending is not None

    def _start(self, waypoints: Tuple[Waypoint, ...], north: float, east: float,
               down: float) -> None:
        first = waypoints[0]
        run_in = math.hypot(first.north - north, first.east - east) > max(
            self.settings.switch_distance, 1.0)
        if run_in:
            waypoints = (Waypoint(north, east, down, first.speed),) + waypoints
        if self.follower is not None and self.follower.depth_setpoint is not None:
            down = self.follower.depth_setpoint  # bumpless: from the set point flown
        legs = build_legs(waypoints, self.settings.dive_angle, start_depth=down)
        self.run_in = int(run_in)
        if self.follower is None:
            self.follower = PathFollower(legs, self.settings)
        else:
            self.follower.replace_legs(legs)

    def step(self, north: float, east: float, down: float) -> Optional[GuidanceOutput]:
        """Return the set points for the vehicle at (north, east, down) (m); None with no path."""
        if not all(math.isfinite(value) for value in (north, east, down)):
            raise ValueError(f'position must be finite, got ({north}, {east}, {down})')
        if self._pending is not None:
            self._start(self._pending, north, east, down)
            self._pending = None
        if self.follower is None:
            return None
        return self.follower.step(north, east)


def make_guide(params: Mapping[str, Mapping[str, Any]], law: Optional[LosLaw] = None) -> Guide:
    """Build the :class:`Guide` of a params file (tuning and accepted ranges)."""
    ranges = setpoint_ranges(params)
    return Guide(guidance_settings(params, law), ranges['depth'], ranges['speed'])

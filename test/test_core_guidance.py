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

"""The LOS laws against analytic results, leg switching, depth ramps, the guide's path checks."""

import math

from auv_mpc_ros.core.frames import wrap_angle
from auv_mpc_ros.core.guidance import (
    build_legs, crab_equilibrium, crab_rate, cross_current, GuidanceSettings, los_heading,
    los_offset, LosLaw, PathFollower, ramped_depth, track_errors, Waypoint)
from auv_mpc_ros.core.guide import check_waypoints, Guide
import pytest

SPEED = 1.54
#: 0.3 m/s towards north-east: across a line running north, 0.212 m/s to starboard.
CURRENT = (0.3 * math.cos(math.pi / 4), 0.3 * math.sin(math.pi / 4))


def straight(length=3000.0, angle=0.0, depth=20.0):
    return [Waypoint(0.0, 0.0, depth, SPEED),
            Waypoint(length * math.cos(angle), length * math.sin(angle), depth, SPEED)]


def fly_kinematic(follower, steps, current=CURRENT, lag=1.0, start=(0.0, 0.0), heading=0.0):
    """Fly a vehicle at SPEED through the water whose heading lags the set point (lag s)."""
    north, east = start
    period = follower.settings.period
    outputs = []
    for _ in range(steps):
        output = follower.step(north, east)
        outputs.append(output)
        heading += period / lag * wrap_angle(output.setpoints.heading - heading)
        north += period * (SPEED * math.cos(heading) + current[0])
        east += period * (SPEED * math.sin(heading) + current[1])
    return outputs


def test_track_errors_are_along_and_to_starboard_of_the_leg():
    start = Waypoint(10.0, 20.0, 0.0, SPEED)
    # A leg running east: a point 3 m south of it is 3 m to starboard.
    assert track_errors(10.0 - 3.0, 25.0, start, math.pi / 2) == pytest.approx((5.0, 3.0))
    assert track_errors(14.0, 20.0, start, 0.0) == pytest.approx((4.0, 0.0))


def test_los_heading_points_at_the_lookahead_point():
    assert los_heading(0.3, 0.0, 10.0) == pytest.approx(0.3)
    assert los_heading(0.0, 10.0, 10.0) == pytest.approx(-math.pi / 4)  # to port, back on
    assert los_heading(math.pi, -10.0, 10.0, crab=0.1) == pytest.approx(
        wrap_angle(math.pi - 0.1 + math.pi / 4))
    with pytest.raises(ValueError):
        los_heading(0.0, 1.0, 0.0)


def test_crab_rate_follows_the_error_and_saturates_at_gain_times_lookahead():
    assert crab_rate(0.0, 10.0, 0.01) == 0.0
    assert crab_rate(1.0, 10.0, 0.01) > 0.0 > crab_rate(-1.0, 10.0, 0.01)
    assert crab_rate(1e6, 10.0, 0.01) == pytest.approx(0.1, rel=1e-6)


def test_crab_equilibrium_and_the_plain_los_offset():
    across = cross_current(*CURRENT, 0.0)
    assert across == pytest.approx(0.3 / math.sqrt(2.0))
    beta = crab_equilibrium(across, SPEED)
    assert math.sin(beta) * SPEED == pytest.approx(across)
    assert los_offset(across, SPEED, 10.0) == pytest.approx(10.0 * math.tan(beta))
    with pytest.raises(ValueError):
        crab_equilibrium(2.0, SPEED)


@pytest.mark.parametrize('angle', [0.0, 2.0, -2.5])
def test_alos_removes_the_crab_angle_and_plain_los_keeps_its_offset(angle):
    beta = crab_equilibrium(cross_current(*CURRENT, angle), SPEED)
    adaptive = PathFollower(build_legs(straight(angle=angle), 0.26), GuidanceSettings())
    last = fly_kinematic(adaptive, 1500, heading=angle)[-1]
    assert abs(last.cross_track) < 1e-3
    assert last.crab == pytest.approx(beta, abs=1e-4)
    settings = GuidanceSettings(law=LosLaw.LOS)
    plain = PathFollower(build_legs(straight(angle=angle), 0.26), settings)
    last = fly_kinematic(plain, 1500, heading=angle)[-1]
    assert last.crab == 0.0
    assert last.cross_track == pytest.approx(settings.lookahead * math.tan(beta), rel=1e-3)


def test_ramped_depth_keeps_to_the_dive_angle_and_holds_the_end_depth():
    angle = math.radians(15.0)
    assert ramped_depth(-5.0, 0.0, 20.0, angle) == 0.0
    assert ramped_depth(10.0, 0.0, 20.0, angle) == pytest.approx(10.0 * math.tan(angle))
    assert ramped_depth(500.0, 0.0, 20.0, angle) == 20.0
    assert ramped_depth(10.0, 20.0, 5.0, angle) == pytest.approx(20.0 - 10.0 * math.tan(angle))


def test_a_depth_change_too_steep_for_its_leg_carries_on_into_the_next():
    waypoints = [Waypoint(0.0, 0.0, 0.0, SPEED), Waypoint(20.0, 0.0, 30.0, SPEED),
                 Waypoint(200.0, 0.0, 30.0, SPEED)]
    first, second = build_legs(waypoints, math.radians(15.0))
    assert second.start_depth == pytest.approx(20.0 * math.tan(math.radians(15.0)))
    assert second.end_depth == 30.0
    assert first.speed == waypoints[0].speed


@pytest.mark.parametrize('waypoints, message', [
    ([Waypoint(0.0, 0.0, 5.0, SPEED)], 'at least two'),
    ([Waypoint(0.0, 0.0, 5.0, SPEED), Waypoint(0.0, 0.0, 5.0, SPEED)], 'duplicates'),
])
def test_bad_paths_are_rejected(waypoints, message):
    with pytest.raises(ValueError, match=message):
        build_legs(waypoints, 0.26)


def test_bad_settings_and_waypoints_are_rejected():
    for bad in ({'lookahead': 0.0}, {'adaptation_gain': -1.0}, {'period': math.nan},
                {'dive_angle': 2.0}, {'max_crab': 2.0}, {'law': 'alos'}):
        with pytest.raises(ValueError):
            GuidanceSettings(**bad)
    with pytest.raises(ValueError):
        Waypoint(0.0, math.nan, 0.0, SPEED)
    follower = PathFollower(build_legs(straight(), 0.26))
    with pytest.raises(ValueError):
        follower.step(math.inf, 0.0)


def test_legs_switch_by_along_track_distance_even_far_off_the_corner():
    corner = [Waypoint(0.0, 0.0, 5.0, SPEED), Waypoint(100.0, 0.0, 5.0, SPEED),
              Waypoint(100.0, 100.0, 5.0, SPEED)]
    follower = PathFollower(build_legs(corner, 0.26), GuidanceSettings(switch_distance=10.0))
    # 40 m off the line, well outside any circle of acceptance around the corner.
    assert follower.step(89.0, -40.0).leg == 0
    assert follower.step(91.0, -40.0).leg == 1
    output = follower.step(150.0, 120.0)
    assert output.complete and output.leg == 1


def test_the_return_line_starts_with_the_opposite_crab():
    line = 200.0
    there_and_back = [Waypoint(0.0, 0.0, 5.0, SPEED), Waypoint(line, 0.0, 5.0, SPEED),
                      Waypoint(line, 1.0, 5.0, SPEED), Waypoint(0.0, 1.0, 5.0, SPEED)]
    follower = PathFollower(build_legs(there_and_back, 0.26),
                            GuidanceSettings(switch_distance=5.0))
    current = (0.0, 0.2)  # purely across the lines
    outputs = fly_kinematic(follower, 1000, current=current)
    learned = next(o for o in reversed(outputs) if o.leg == 0).crab
    assert learned == pytest.approx(crab_equilibrium(0.2, SPEED), rel=0.02)
    back = next(o for o in outputs if o.leg == 2)
    # The 1 m leg taught nothing about the cross current: the crab comes from the memory.
    assert back.crab == pytest.approx(-learned, rel=0.05)


def guide():
    return Guide(GuidanceSettings(), depth_range=(0.0, 100.0), speed_range=(0.0, 2.5))


def guide_flown_north():
    """Return a guide after 100 m north on a straight path, 0.5 m off it: it crabs."""
    flying = guide()
    flying.set_path(straight(length=500.0))
    for north in range(0, 100, 2):
        flying.step(float(north), 0.5, 20.0)
    return flying


@pytest.mark.parametrize('waypoint, message', [
    (Waypoint(100.0, 0.0, 150.0, SPEED), 'depth'),
    (Waypoint(100.0, 0.0, 10.0, 3.0), 'speed'),
    (Waypoint(100.0, 0.0, 10.0, 0.0), 'speed'),
])
def test_the_guide_rejects_out_of_range_paths_and_keeps_the_last_valid_one(waypoint, message):
    flying = guide()
    flying.set_path(straight(length=200.0))
    before = flying.step(0.0, 0.0, 20.0)
    with pytest.raises(ValueError, match=message):
        flying.set_path([Waypoint(0.0, 0.0, 10.0, SPEED), waypoint])
    with pytest.raises(ValueError):
        check_waypoints([waypoint], (0.0, 100.0), (0.0, 2.5))
    after = flying.step(0.0, 0.0, 20.0)
    assert after.leg == before.leg and after.setpoints.depth == before.setpoints.depth


def test_the_guide_has_nothing_to_say_without_a_path():
    assert guide().step(0.0, 0.0, 0.0) is None


def test_a_new_path_starts_from_the_vehicle_bumplessly():
    flying = guide_flown_north()
    crab = flying.follower.crab
    assert crab != 0.0
    flying.set_path([Waypoint(100.0, 200.0, 40.0, 1.2), Waypoint(300.0, 200.0, 40.0, 1.2)])
    output = flying.step(100.0, 0.5, 20.0)
    assert flying.run_in == 1 and output.leg == 0  # the run-in leg from here
    assert output.setpoints.depth == 20.0  # the depth ramp starts at the vehicle's depth
    assert output.cross_track == pytest.approx(0.0, abs=1e-12)
    # The crab of the run-in leg (running east) comes from the current estimate across north.
    assert output.crab == pytest.approx(0.0, abs=1e-12)
    assert output.setpoints.speed == 1.2
    assert output.setpoints.heading == pytest.approx(math.pi / 2)


def test_a_new_path_along_the_same_current_keeps_the_current_estimate():
    flying = guide_flown_north()
    crab = flying.follower.crab
    flying.set_path([Waypoint(100.0, 0.5, 20.0, 1.2), Waypoint(300.0, 0.5, 20.0, 1.2)])
    output = flying.step(100.0, 0.5, 20.0)
    assert flying.run_in == 0
    # The same cross current (m/s) at the new speed: a larger crab.
    assert 1.2 * math.sin(output.crab) == pytest.approx(SPEED * math.sin(crab))


def test_the_crab_adapts_only_once_the_leg_is_captured():
    follower = PathFollower(build_legs(straight(), 0.26), GuidanceSettings(capture_distance=2.0))
    for _ in range(10):
        assert follower.step(10.0, 8.0).crab == 0.0  # 8 m off: the turn onto the leg
    follower.step(12.0, 1.5)
    assert follower.step(14.0, 1.5).crab > 0.0
    assert follower.step(16.0, 8.0).crab > 0.0  # captured: it keeps adapting


def test_the_depth_set_point_is_continuous_across_a_leg_switch():
    angle = 0.2
    dive = [Waypoint(0.0, 0.0, 0.0, SPEED), Waypoint(100.0, 0.0, 20.0, SPEED),
            Waypoint(300.0, 0.0, 20.0, SPEED)]
    follower = PathFollower(build_legs(dive, angle), GuidanceSettings(dive_angle=angle))
    before = follower.step(89.9, 0.0)
    after = follower.step(90.1, 0.0)
    assert (before.leg, after.leg) == (0, 1)
    # The ramp goes on from the switch (it would have reached 20 m only at 98.7 m).
    assert after.setpoints.depth - before.setpoints.depth == pytest.approx(0.2 * math.tan(angle))
    assert follower.step(200.0, 0.0).setpoints.depth == 20.0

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

"""NED/FRD <-> ENU/FLU conversions, quaternions and angle wrapping against scipy."""

import math

from auv_mpc_ros.core import frames
from hypothesis import given, strategies as st
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

angles = st.floats(-math.pi, math.pi, allow_nan=False)
pitches = st.floats(-1.5, 1.5, allow_nan=False)
# ENU from NED (world) and FRD from FLU (body): both are their own inverse.
WORLD_SWAP = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
BODY_SWAP = np.diag([1.0, -1.0, -1.0])


def zyx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    return Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_matrix()


@pytest.mark.parametrize('angle, wrapped', [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3.0 * math.pi, math.pi),
    (-0.5 * math.pi, -0.5 * math.pi), (2.0 * math.pi + 0.25, 0.25), (-4.0, 2.0 * math.pi - 4.0),
])
def test_wrap_angle_values(angle, wrapped):
    assert frames.wrap_angle(angle) == pytest.approx(wrapped, abs=1e-12)


@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_wrap_angle_range_and_equivalence(angle):
    wrapped = float(frames.wrap_angle(angle))
    assert -math.pi < wrapped <= math.pi
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-9)


def test_wrap_angle_arrays():
    wrapped = frames.wrap_angle(np.array([-math.pi, 4.0, -7.0]))
    np.testing.assert_allclose(wrapped, [math.pi, 4.0 - 2 * math.pi, -7.0 + 2 * math.pi])


@given(angles, pitches, angles)
def test_quaternion_matches_scipy_and_round_trips(roll, pitch, yaw):
    quaternion = np.array(frames.quaternion_from_euler(roll, pitch, yaw))
    reference = Rotation.from_euler('ZYX', [yaw, pitch, roll]).as_quat()  # x, y, z, w
    assert min(np.abs(quaternion - reference).max(),
               np.abs(quaternion + reference).max()) < 1e-12
    assert np.linalg.norm(quaternion) == pytest.approx(1.0, abs=1e-12)
    back = np.array(frames.euler_from_quaternion(*quaternion))
    np.testing.assert_allclose(zyx(*back), zyx(roll, pitch, yaw), atol=1e-9)
    np.testing.assert_allclose(back[1], pitch, atol=1e-9)


def test_euler_from_unnormalised_quaternion():
    x, y, z, w = frames.quaternion_from_euler(0.1, -0.2, 0.3)
    np.testing.assert_allclose(
        frames.euler_from_quaternion(2 * x, 2 * y, 2 * z, 2 * w), (0.1, -0.2, 0.3), atol=1e-12)


@pytest.mark.parametrize('quaternion', [(0.0, 0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 1.0)])
def test_euler_from_invalid_quaternion(quaternion):
    with pytest.raises(ValueError, match='not a rotation'):
        frames.euler_from_quaternion(*quaternion)


@given(angles, pitches, angles)
def test_swap_euler_is_the_frame_change(roll, pitch, yaw):
    # R_enu_flu = WORLD_SWAP R_ned_frd BODY_SWAP (REP 103 vs the marine convention).
    expected = WORLD_SWAP @ zyx(roll, pitch, yaw) @ BODY_SWAP
    swapped = frames.swap_euler(roll, pitch, yaw)
    np.testing.assert_allclose(zyx(*swapped), expected, atol=1e-12)
    np.testing.assert_allclose(zyx(*frames.swap_euler(*swapped)), zyx(roll, pitch, yaw),
                               atol=1e-12)


@pytest.mark.parametrize('heading, enu_yaw', [
    (0.0, 0.5 * math.pi),            # north
    (0.5 * math.pi, 0.0),            # east
    (math.pi, -0.5 * math.pi),       # south
    (-0.5 * math.pi, math.pi),       # west
])
def test_compass_heading_to_enu_yaw(heading, enu_yaw):
    assert frames.swap_euler(0.0, 0.0, heading)[2] == pytest.approx(enu_yaw, abs=1e-12)


def test_swap_world_and_body():
    assert frames.swap_world(10.0, 20.0, 30.0) == (20.0, 10.0, -30.0)
    assert frames.swap_world(*frames.swap_world(1.0, 2.0, 3.0)) == (1.0, 2.0, 3.0)
    assert frames.swap_body(1.0, 2.0, 3.0) == (1.0, -2.0, -3.0)

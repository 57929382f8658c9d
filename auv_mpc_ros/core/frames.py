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
Marine (NED world, FRD body) <-> ROS (ENU world, FLU body, REP 103) conversions.

The core works in NED / forward-starboard-down with ZYX Euler angles (roll,
pitch nose-up positive, heading clockwise from north).  ROS messages use ENU /
forward-left-up, where yaw is counter-clockwise from east.  Swapping the two
conventions is the same map in both directions:

* position: (x, y, z) -> (y, x, -z)
* body vectors (velocity, angular rate): (x, y, z) -> (x, -y, -z)
* Euler angles: (roll, pitch, yaw) -> (roll, -pitch, pi/2 - yaw)

Quaternions are (x, y, z, w), as in ``geometry_msgs/Quaternion``.  All
functions take scalars or numpy arrays (element-wise) and use radians.
"""

from dataclasses import replace
import math
from typing import Tuple

import numpy as np

from .vehicle import VehicleState

Triple = Tuple[float, float, float]


def wrap_angle(angle):
    """Wrap an angle (rad) into (-pi, pi]; element-wise for arrays, a float for a number."""
    if isinstance(angle, (float, int)):  # the controllers' per-step path: no array overhead
        if not math.isfinite(angle):
            return math.nan
        wrapped = math.remainder(angle, 2.0 * math.pi)
        return math.pi if wrapped <= -math.pi else wrapped
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


def swap_world(x, y, z) -> Triple:
    """Convert a world-frame position or vector NED -> ENU (or ENU -> NED): (y, x, -z)."""
    return y, x, -z


def swap_body(x, y, z) -> Triple:
    """Convert a body-frame vector FRD -> FLU (or FLU -> FRD): (x, -y, -z)."""
    return x, -y, -z


def swap_euler(roll, pitch, yaw) -> Triple:
    """
    Convert the ZYX Euler angles of the body, NED/FRD <-> ENU/FLU (rad).

    Maps (roll, pitch, yaw) to (roll, -pitch, pi/2 - yaw) with the yaw wrapped
    into (-pi, pi]; the map is its own inverse.
    """
    return roll, -pitch, wrap_angle(0.5 * np.pi - yaw)


def quaternion_from_euler(roll, pitch, yaw) -> Tuple[float, float, float, float]:
    """Return the unit quaternion (x, y, z, w) of Rz(yaw) Ry(pitch) Rx(roll) (rad)."""
    cr, sr = np.cos(0.5 * roll), np.sin(0.5 * roll)
    cp, sp = np.cos(0.5 * pitch), np.sin(0.5 * pitch)
    cy, sy = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def euler_from_quaternion(x, y, z, w) -> Triple:
    """
    ZYX Euler angles (roll, pitch, yaw) in rad of the quaternion (x, y, z, w).

    The quaternion is normalised first; pitch lies in [-pi/2, pi/2], roll and
    yaw in (-pi, pi].  ValueError for a zero or non-finite quaternion.
    """
    norm = np.sqrt(x * x + y * y + z * z + w * w)
    if not np.all(np.isfinite(norm)) or np.any(norm == 0.0):
        raise ValueError(f'quaternion ({x}, {y}, {z}, {w}) is not a rotation')
    x, y, z, w = x / norm, y / norm, z / norm, w / norm
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return wrap_angle(roll), pitch, wrap_angle(yaw)


def through_odometry(state: VehicleState) -> VehicleState:
    """
    Return ``state`` as a controller receives it from a ROS ``nav_msgs/Odometry``.

    Positions and velocities cross the NED <-> ENU swaps exactly; the attitude
    travels as an ENU quaternion and comes back rounded at ~1e-16 rad.  The
    headless simulator applies this to reproduce the ROS loop bit for bit.
    """
    roll, pitch, yaw = swap_euler(*euler_from_quaternion(*quaternion_from_euler(
        *swap_euler(state.roll, state.pitch, state.yaw))))
    return replace(state, roll=float(roll), pitch=float(pitch), yaw=float(yaw))

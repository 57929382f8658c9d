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
Messages <-> core types: Odometry (ENU/FLU, REP 103) and the marine VehicleState.

``nav_msgs/Odometry`` carries the pose of ``base_link`` (FLU) in ``odom``
(ENU) and the twist in ``base_link``; the core's NED/FRD values are converted
with :mod:`auv_mpc_ros.core.frames`.  Odometry has no room for the actuator
positions, so they travel in a ``sensor_msgs/JointState`` with the same stamp
(joints ``rudder`` and ``stern_plane`` in rad with the marine signs,
``propeller`` with the thrust in N as its effort).
"""

import math
from typing import Tuple

from auv_mpc_ros.core import frames
from auv_mpc_ros.core.state_integrity import NANOSECONDS
from auv_mpc_ros.core.vehicle import VehicleState
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

ODOM_FRAME = 'odom'
BASE_FRAME = 'base_link'
ACTUATOR_JOINTS = ('rudder', 'stern_plane', 'propeller')
#: Largest | |q| - 1 | of an accepted orientation quaternion.
QUATERNION_TOLERANCE = 1e-3


def time_message(nanoseconds: int) -> Time:
    """Return a builtin_interfaces/Time from integer nanoseconds."""
    sec, nanosec = divmod(int(nanoseconds), NANOSECONDS)
    return Time(sec=sec, nanosec=nanosec)


def nanoseconds(stamp: Time) -> int:
    """Return the integer nanoseconds of a builtin_interfaces/Time."""
    return stamp.sec * NANOSECONDS + stamp.nanosec


def state_to_odometry(state: VehicleState, stamp: Time,
                      position_variance: float = 0.0, angle_variance: float = 0.0,
                      linear_variance: float = 0.0, angular_variance: float = 0.0) -> Odometry:
    """
    Return the Odometry of ``state`` (NED/FRD) in REP 103 frames, diagonal covariances.

    :param stamp: header stamp.
    :param position_variance: variance of each position axis (m^2); likewise
        ``angle_variance`` (rad^2), ``linear_variance`` ((m/s)^2) and
        ``angular_variance`` ((rad/s)^2) for the other blocks.
    """
    message = Odometry()
    message.header.stamp = stamp
    message.header.frame_id = ODOM_FRAME
    message.child_frame_id = BASE_FRAME
    pose, twist = message.pose, message.twist
    position = pose.pose.position
    position.x, position.y, position.z = (
        float(v) for v in frames.swap_world(state.north, state.east, state.down))
    orientation = pose.pose.orientation
    orientation.x, orientation.y, orientation.z, orientation.w = (
        float(v) for v in frames.quaternion_from_euler(
            *frames.swap_euler(state.roll, state.pitch, state.yaw)))
    linear, angular = twist.twist.linear, twist.twist.angular
    linear.x, linear.y, linear.z = (float(v) for v in frames.swap_body(state.u, state.v, state.w))
    angular.x, angular.y, angular.z = (
        float(v) for v in frames.swap_body(state.p, state.q, state.r))
    for i, variance in enumerate((position_variance, angle_variance)):
        for j in range(3):
            pose.covariance[(3 * i + j) * 7] = variance
    for i, variance in enumerate((linear_variance, angular_variance)):
        for j in range(3):
            twist.covariance[(3 * i + j) * 7] = variance
    return message


def check_frames(message: Odometry) -> None:
    """Raise ValueError unless ``message`` is the pose of ``base_link`` in ``odom`` (REP 105)."""
    frames_in = (message.header.frame_id, message.child_frame_id)
    if frames_in != (ODOM_FRAME, BASE_FRAME):
        raise ValueError(f'odometry frames (frame_id, child_frame_id) = {frames_in}, expected '
                         f'{(ODOM_FRAME, BASE_FRAME)}')


def odometry_to_state(message: Odometry) -> VehicleState:
    """
    Return the VehicleState (NED/FRD) of an Odometry message in REP 103 frames.

    The actuator fields are zero: they come from the :func:`actuators_message` of the
    same stamp (:func:`actuator_state`, joined by :mod:`auv_mpc_ros.nodes.state_halves`).
    Raises ValueError for a non-finite field or a quaternion whose norm is not
    within :data:`QUATERNION_TOLERANCE` of 1.
    """
    pose, twist = message.pose.pose, message.twist.twist
    q = pose.orientation
    values = (pose.position.x, pose.position.y, pose.position.z, q.x, q.y, q.z, q.w,
              twist.linear.x, twist.linear.y, twist.linear.z,
              twist.angular.x, twist.angular.y, twist.angular.z)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'odometry has non-finite fields: {values}')
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if abs(norm - 1.0) > QUATERNION_TOLERANCE:
        raise ValueError(f'odometry orientation is not a unit quaternion (norm {norm:.6g})')
    north, east, down = frames.swap_world(pose.position.x, pose.position.y, pose.position.z)
    roll, pitch, yaw = frames.swap_euler(*frames.euler_from_quaternion(q.x, q.y, q.z, q.w))
    u, v, w = frames.swap_body(twist.linear.x, twist.linear.y, twist.linear.z)
    p, q_rate, r = frames.swap_body(twist.angular.x, twist.angular.y, twist.angular.z)
    return VehicleState(north=north, east=east, down=down, roll=float(roll),
                        pitch=float(pitch), yaw=float(yaw), u=u, v=v, w=w, p=p, q=q_rate, r=r)


def actuators_message(state: VehicleState, stamp: Time) -> JointState:
    """Return the actuator positions of ``state`` as a JointState (thrust N as effort)."""
    message = JointState(name=list(ACTUATOR_JOINTS),
                         position=[state.rudder, state.stern_plane, 0.0],
                         effort=[0.0, 0.0, state.thrust])
    message.header.stamp = stamp
    return message


def actuator_values(message: JointState) -> Tuple[float, float, float]:
    """
    Return (rudder rad, stern_plane rad, thrust N) of an :func:`actuators_message`.

    Raises ValueError when a joint is missing or a value is not finite.
    """
    try:
        index = [message.name.index(joint) for joint in ACTUATOR_JOINTS]
        values = (message.position[index[0]], message.position[index[1]],
                  message.effort[index[2]])
    except (ValueError, IndexError):
        raise ValueError(f'actuator state needs joints {ACTUATOR_JOINTS} with fin positions '
                         f'and propeller effort, got {list(message.name)}') from None
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'actuator state has non-finite values: {values}')
    return values


def actuator_state(message: JointState) -> VehicleState:
    """
    Return the actuator fields of an :func:`actuators_message` as a VehicleState (others zero).

    Raises ValueError as :func:`actuator_values` does.
    """
    rudder, stern_plane, thrust = actuator_values(message)
    return VehicleState(rudder=rudder, stern_plane=stern_plane, thrust=thrust)

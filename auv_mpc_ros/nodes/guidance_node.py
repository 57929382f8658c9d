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
The guidance node: a path in; heading, depth and speed set points, progress and diagnostics out.

Wraps a core :class:`~auv_mpc_ros.core.guide.Guide`.  Topics (relative names,
under the node's namespace):

* ``odom`` (nav_msgs/Odometry, ENU) in: the vehicle's position.
* ``mission/path`` (nav_msgs/Path) in: poses in frame ``odom`` (ENU: x east,
  y north, depth = -z), flown at ``path_speed``; reliable and volatile, so any
  publisher (volatile or latched) matches.  A new path replaces the mission
  from the vehicle's position.
* ``setpoint/speed``, ``setpoint/heading``, ``setpoint/depth`` (std_msgs/Float64,
  latched as the controllers subscribe): m/s, compass rad, m down.
* ``mission/progress`` (std_msgs/Float64MultiArray, :data:`PROGRESS_FIELDS`):
  leg (-1 for the run-in leg to the first waypoint), along-track (m),
  cross-track (m, + to starboard), crab estimate (rad), complete (0/1).
* ``/diagnostics``: mission state, leg, cross-track error; WARN above
  ``cross_track_warn`` once a leg is captured, after a rejected path, or with no path.

In lockstep the node steps on each new odometry stamp (the controllers fly its
set points from the next instant); otherwise on a timer at ``control_period``
with the latest odometry.  A bad path (empty, one waypoint, duplicates, a depth
or speed outside the controllers' ``setpoint.*`` ranges, NaN, another frame) is
rejected with one log line and the current mission (or the hold) goes on; a
bad ``mission_file`` stops the node with one line and exit code 1.
"""

import functools
import math
import sys
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple

from auv_mpc_ros.core.autopilot import AXES, node_name, SETPOINT_FIELDS
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.guidance import GuidanceOutput, Waypoint
from auv_mpc_ros.core.guide import GUIDANCE_NODE, guidance_settings, make_guide
from auv_mpc_ros.core.mission import find_mission_file, load_mission
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.diagnostics import diagnostic_array
from auv_mpc_ros.nodes.node_process import params_files, run_node
from auv_mpc_ros.nodes.params import declare_parameters, ParameterError, watch_parameters
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry, Path
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

PATH_TOPIC = 'mission/path'
PROGRESS_TOPIC = 'mission/progress'
#: The values of a progress message, in order (the layout's label lists them too).
PROGRESS_FIELDS = ('leg', 'along_track', 'cross_track', 'crab', 'complete')
#: Paths: reliable and volatile (matches volatile and transient-local publishers alike).
PATH_QOS = qos.reliable(1)
PROGRESS_QOS = qos.reliable(10)
#: The sections of the params file the guidance checks paths against.
CONTROLLER_SECTIONS = tuple(node_name(axis) for axis in AXES)
_WARN_PERIOD = 5.0  # s between repeated warnings


def progress_message(values: Sequence[float]) -> Float64MultiArray:
    """Return a progress message: ``values`` in :data:`PROGRESS_FIELDS` order, labelled."""
    message = Float64MultiArray(data=[float(value) for value in values])
    message.layout.dim = [MultiArrayDimension(label=','.join(PROGRESS_FIELDS),
                                              size=len(PROGRESS_FIELDS),
                                              stride=len(PROGRESS_FIELDS))]
    return message


def path_waypoints(message: Path, speed: float) -> Tuple[Waypoint, ...]:
    """
    Return the waypoints (NED, depth down) of a nav_msgs/Path in frame ``odom`` (ENU).

    Every leg is flown at ``speed`` (m/s).  ValueError for an empty path, a
    frame other than ``odom`` (the path's or a pose's) or a non-finite position.
    """
    frame = message.header.frame_id
    if frame != conversions.ODOM_FRAME:
        raise ValueError(f'path in frame {frame!r}; expected {conversions.ODOM_FRAME!r}')
    if not message.poses:
        raise ValueError('empty path')
    waypoints = []
    for index, pose in enumerate(message.poses):
        if pose.header.frame_id not in ('', frame):
            raise ValueError(f'pose {index} in frame {pose.header.frame_id!r}; expected '
                             f'{frame!r}')
        p = pose.pose.position
        if not all(math.isfinite(value) for value in (p.x, p.y, p.z)):
            raise ValueError(f'pose {index} is not finite: ({p.x}, {p.y}, {p.z})')
        waypoints.append(Waypoint(north=p.y, east=p.x, depth=-p.z, speed=speed))
    return tuple(waypoints)


def controller_params(args: Optional[Sequence[str]] = None) -> Dict[str, Dict[str, Any]]:
    """
    Return the controllers' sections of the params files named in the ROS args.

    Those of the installed params file, updated by every ``--params-file`` of
    ``args`` (or sys.argv): the set-point ranges and pitch limit paths are checked against.
    """
    params = load_params()
    sections = {name: dict(params[name]) for name in CONTROLLER_SECTIONS}
    for path in params_files(args):
        loaded = load_params(path)
        for name in CONTROLLER_SECTIONS:
            sections[name].update(loaded.get(name, {}))
    return sections


class GuidanceNode(Node):
    """
    Survey guidance: flies a mission file or ``mission/path`` with the LOS law of the params.

    :param namespace: node namespace (``/auv`` by default).
    :param controllers: the controllers' params sections (default: the
        installed params file), for the accepted depths, speeds and the pitch limit.
    :param kwargs: passed to :class:`rclpy.node.Node` (``context``, ``cli_args``,
        ``parameter_overrides``, ...).
    """

    def __init__(self, namespace: str = qos.NAMESPACE,
                 controllers: Optional[Mapping[str, Mapping[str, Any]]] = None, **kwargs):
        """Declare the parameters, load the mission file if any, wire the topics."""
        super().__init__(GUIDANCE_NODE, namespace=namespace, **kwargs)
        self.params = declare_parameters(self, GUIDANCE_NODE)
        self._controllers = dict(controller_params([]) if controllers is None else controllers)
        self.mission_name = ''
        try:
            self.guide = make_guide(self._all_params(self.params))
            if self.params['mission_file']:
                mission = load_mission(find_mission_file(self.params['mission_file']))
                self.guide.set_path(mission.waypoints)
                self.mission_name = mission.name
        except ValueError as error:
            raise ParameterError(str(error)) from None
        self.lockstep = self.params['lockstep']
        self.state: Optional[VehicleState] = None
        self.last_output: Optional[GuidanceOutput] = None
        #: Counts since the start: paths accepted and rejected, odometry messages rejected.
        self.accepted_paths = 0
        self.rejected_paths = 0
        self.rejected_states = 0
        self._problem = ''
        self._odom_stamp = -1
        self._setpoint_publishers = {
            axis: self.create_publisher(Float64, qos.SETPOINT_TOPICS[axis], qos.SETPOINT_QOS)
            for axis in AXES}
        self._progress_publisher = self.create_publisher(
            Float64MultiArray, PROGRESS_TOPIC, PROGRESS_QOS)
        self._diagnostics_publisher = self.create_publisher(
            DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS_QOS)
        self.create_subscription(Odometry, qos.ODOM_TOPIC, self._on_odom, qos.STATE_QOS)
        self._path_topic = self.create_subscription(
            Path, PATH_TOPIC, self._on_path, PATH_QOS).topic_name
        self.timer = None if self.lockstep else self.create_timer(
            self.params['control_period'], self._guarded_step)
        watch_parameters(self, self.params, self._check, self._apply)
        self.get_logger().info(
            f'{self.guide.settings.law.value} guidance every {self.params["control_period"]} s'
            + (f', mission {self.mission_name!r}' if self.mission_name
               else f', waiting for a path on {self._path_topic}'))

    def _all_params(self, guidance: Mapping[str, Any]) -> Dict[str, Mapping[str, Any]]:
        return {GUIDANCE_NODE: guidance, **self._controllers}

    def _check(self, candidate: Mapping[str, Any]) -> None:
        guidance_settings(self._all_params(candidate))

    def _apply(self, values: Mapping[str, Any]) -> None:
        settings = guidance_settings(self._all_params(values))
        self.guide.settings = settings
        if self.guide.follower is not None:
            self.guide.follower.settings = settings
        self.get_logger().info(f'guidance parameters changed ({settings.law.value}); the '
                               'mission goes on')

    def step(self) -> Optional[GuidanceOutput]:
        """
        One guidance step on the latest state: publish the set points, progress, diagnostics.

        Returns the output, or None while there is no state or no path.
        """
        if self.state is None:
            self._publish_diagnostics(DiagnosticStatus.WARN, 'waiting for odometry')
            return None
        state = self.state
        output = self.guide.step(state.north, state.east, state.down)
        if output is None:
            self._publish_diagnostics(DiagnosticStatus.WARN,
                                      f'no mission: waiting for a path on {self._path_topic}')
            return None
        self.last_output = output
        for axis in AXES:
            value = getattr(output.setpoints, SETPOINT_FIELDS[axis])
            self._setpoint_publishers[axis].publish(Float64(data=value))
        leg = output.leg - self.guide.run_in
        values = (float(leg), output.along_track, output.cross_track, output.crab,
                  float(output.complete))
        self._progress_publisher.publish(progress_message(values))
        level, message = DiagnosticStatus.OK, (
            'mission complete: following the last leg on' if output.complete else
            f'leg {leg} of {len(self.guide.follower.legs) - self.guide.run_in}, cross-track '
            f'{output.cross_track:.2f} m')
        bound = self.params['cross_track_warn']
        if self.guide.follower.captured and abs(output.cross_track) > bound:
            level, message = DiagnosticStatus.WARN, (
                f'cross-track error {output.cross_track:.2f} m beyond {bound} m on leg {leg}')
        if self._problem:
            level, message = DiagnosticStatus.WARN, f'{message}; {self._problem}'
        self._publish_diagnostics(level, message, output)
        return output

    def _publish_diagnostics(self, level: bytes, message: str,
                             output: Optional[GuidanceOutput] = None) -> None:
        follower = self.guide.follower
        state = 'waiting' if follower is None else 'complete' if follower.complete \
            else 'following'
        values = {'state': state, 'mission': self.mission_name,
                  'law': self.guide.settings.law.value,
                  'rejected_paths': str(self.rejected_paths),
                  'rejected_states': str(self.rejected_states)}
        if output is not None:
            values.update({'leg': str(output.leg - self.guide.run_in),
                           'legs': str(len(follower.legs) - self.guide.run_in),
                           'along_track': f'{output.along_track:.3f}',
                           'cross_track': f'{output.cross_track:.3f}',
                           'crab': f'{output.crab:.5f}'})
        stamp = conversions.time_message(self._odom_stamp) if (
            self.lockstep and self._odom_stamp >= 0) else self.get_clock().now().to_msg()
        self._diagnostics_publisher.publish(diagnostic_array(self, level, message, values, stamp))

    def _guarded_step(self) -> None:
        try:
            self.step()
        except Exception as error:  # noqa: B902 - a callback must never raise
            self.get_logger().error(f'guidance step failed: {error!r}',
                                    throttle_duration_sec=_WARN_PERIOD)

    def _on_odom(self, message: Odometry) -> None:
        stamp = conversions.nanoseconds(message.header.stamp)
        if self.lockstep and stamp == self._odom_stamp:
            return  # a repeat of the instant the plant is waiting on
        try:
            self.state = conversions.odometry_to_state(message)
        except ValueError as error:
            self.rejected_states += 1
            self.get_logger().warn(f'ignored {qos.ODOM_TOPIC} message: {error}',
                                   throttle_duration_sec=_WARN_PERIOD)
            return
        self._odom_stamp = stamp
        if self.lockstep:
            self._guarded_step()

    def _on_path(self, message: Path) -> None:
        try:
            waypoints = path_waypoints(message, self.params['path_speed'])
            self.guide.set_path(waypoints)
        except ValueError as error:
            self.rejected_paths += 1
            keeping = 'keeping the current mission' if self.guide.has_path else 'holding'
            self._problem = f'rejected path on {self._path_topic}: {error}'
            self.get_logger().error(f'{self._problem}; {keeping}')
            return
        self._problem = ''
        self.accepted_paths += 1
        self.mission_name = self._path_topic
        self.get_logger().info(f'new path of {len(waypoints)} waypoints on {self._path_topic}: '
                               'flying it from the current position')


def main(args=None) -> int:
    """Run the guidance node until SIGINT / SIGTERM; exit 1 on a bad parameter or mission file."""
    try:
        controllers = controller_params(args)
    except (OSError, ValueError) as error:
        print(f'{GUIDANCE_NODE}: ' + ' '.join(str(error).split()), file=sys.stderr)
        return 1
    return run_node(functools.partial(GuidanceNode, controllers=controllers), GUIDANCE_NODE,
                    args)


if __name__ == '__main__':
    sys.exit(main())

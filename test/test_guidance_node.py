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

"""The guidance node: paths in (and rejected), set points, progress and diagnostics out."""

import math

from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.guidance_node import GuidanceNode, main, PATH_TOPIC, path_waypoints, \
    PROGRESS_FIELDS, PROGRESS_QOS, PROGRESS_TOPIC
from auv_mpc_ros.nodes.params import ParameterError
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
import pytest
from rclpy.parameter import Parameter
from std_msgs.msg import Float64, Float64MultiArray
from topic_probe import TopicProbe

NS = 1_000_000_000
PERIOD = 200_000_000


def path_message(points, frame='odom'):
    """Return a nav_msgs/Path through ENU points (x east, y north, z up)."""
    message = Path()
    message.header.frame_id = frame
    for x, y, z in points:
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
        message.poses.append(pose)
    return message


#: 200 m north at 20 m depth, then 100 m east (ENU: x east, y north, z = -depth).
PATH = [(0.0, 0.0, -20.0), (0.0, 200.0, -20.0), (100.0, 200.0, -20.0)]


def test_a_path_in_enu_becomes_ned_waypoints_at_the_path_speed():
    first, second, third = path_waypoints(path_message(PATH), 1.3)
    assert (second.north, second.east, second.depth, second.speed) == (200.0, 0.0, 20.0, 1.3)
    assert (third.north, third.east) == (200.0, 100.0)


@pytest.mark.parametrize('message, problem', [
    (path_message([]), 'empty'),
    (path_message(PATH, frame='map'), 'frame'),
    (path_message([(0.0, 0.0, -5.0), (math.nan, 1.0, -5.0)]), 'not finite'),
])
def test_paths_that_cannot_be_read_are_refused(message, problem):
    with pytest.raises(ValueError, match=problem):
        path_waypoints(message, 1.54)


def test_a_pose_in_another_frame_is_refused():
    message = path_message(PATH)
    message.poses[1].header.frame_id = 'base_link'
    with pytest.raises(ValueError, match='pose 1'):
        path_waypoints(message, 1.54)


class Harness:
    """A guidance node in ``ros.ns`` with a probe publishing states and paths, and listening."""

    def __init__(self, ros, overrides=()):
        self.ros = ros
        self.node = ros.add(GuidanceNode(namespace=ros.ns, context=ros.context,
                                         parameter_overrides=list(overrides)))
        self.probe = TopicProbe(ros)
        self.path = self.probe.node.create_publisher(Path, PATH_TOPIC, qos.reliable(1))
        self.setpoints = {axis: [] for axis in qos.SETPOINT_TOPICS}
        self.progress, self.statuses = [], []
        node = self.probe.node
        for axis, topic in qos.SETPOINT_TOPICS.items():
            node.create_subscription(Float64, topic, lambda m, a=axis: self.setpoints[a].append(
                m.data), qos.SETPOINT_QOS)
        node.create_subscription(Float64MultiArray, PROGRESS_TOPIC,
                                 lambda m: self.progress.append(list(m.data)), PROGRESS_QOS)
        node.create_subscription(DiagnosticArray, qos.DIAGNOSTICS_TOPIC, self._on_diagnostics,
                                 qos.DIAGNOSTICS_QOS)
        self.instant = 0

    def _on_diagnostics(self, message):
        name = self.node.get_fully_qualified_name()
        self.statuses += [status for status in message.status if status.name == name]

    def fly_to(self, north, east, down=20.0):
        """Publish the state of the next instant; wait for the guidance's status of it."""
        self.instant += 1
        count = len(self.statuses)
        self.probe.publish_state(VehicleState(north=north, east=east, down=down, u=1.54),
                                 self.instant * PERIOD)
        assert self.ros.spin(lambda: len(self.statuses) > count)
        return self.statuses[-1]

    def send_path(self, message):
        """Publish a path; wait until the node has accepted or rejected it."""
        def handled():
            return self.node.accepted_paths + self.node.rejected_paths

        count = handled()
        assert self.ros.spin(lambda: self.path.get_subscription_count() > 0)
        self.path.publish(message)
        assert self.ros.spin(lambda: handled() > count)

    def wait_setpoints(self, count):
        """Wait until ``count`` depth set points have come."""
        assert self.ros.spin(lambda: len(self.setpoints['depth']) >= count)


def values(status):
    return {item.key: item.value for item in status.values}


@pytest.fixture
def lockstep(ros):
    return Harness(ros, [Parameter('lockstep', value=True)])


def test_without_a_path_it_holds_and_says_so(lockstep):
    status = lockstep.fly_to(0.0, 0.0)
    assert status.level == DiagnosticStatus.WARN and 'waiting for a path' in status.message
    assert values(status)['state'] == 'waiting'
    assert not any(lockstep.setpoints.values())


def test_a_path_is_flown_from_the_next_state(lockstep):
    lockstep.fly_to(0.0, 0.0)
    lockstep.send_path(path_message(PATH))
    lockstep.fly_to(0.0, 0.0)  # starts it: no run-in leg
    status = lockstep.fly_to(50.0, 1.0)
    assert status.level == DiagnosticStatus.OK and values(status)['state'] == 'following'
    assert values(status)['leg'] == '0' and values(status)['legs'] == '2'
    assert lockstep.ros.spin(lambda: all(lockstep.setpoints.values()) and lockstep.progress)
    assert lockstep.node.accepted_paths == 1
    assert lockstep.setpoints['depth'][-1] == 20.0 and lockstep.setpoints['speed'][-1] == 1.54
    heading = lockstep.setpoints['steering'][-1]
    assert heading < 0.0  # 1 m to starboard of a line north: steer to port
    progress = dict(zip(PROGRESS_FIELDS, lockstep.progress[-1]))
    assert progress['leg'] == 0.0 and progress['cross_track'] == pytest.approx(1.0)
    assert progress['along_track'] == pytest.approx(50.0) and progress['complete'] == 0.0


@pytest.mark.parametrize('message, problem', [
    (path_message([]), 'empty'),
    (path_message(PATH[:1]), 'at least two'),
    (path_message([PATH[0], PATH[0], PATH[1]]), 'duplicates'),
    (path_message([PATH[0], (0.0, 100.0, -150.0)]), 'depth'),
    (path_message([PATH[0], (0.0, math.nan, -5.0)]), 'not finite'),
    (path_message(PATH, frame='map'), 'frame'),
])
def test_bad_paths_are_rejected_and_the_mission_goes_on(lockstep, message, problem):
    lockstep.send_path(path_message(PATH))
    lockstep.fly_to(0.0, 0.0)
    lockstep.fly_to(50.0, 0.0)
    lockstep.send_path(message)
    assert lockstep.node.rejected_paths == 1
    status = lockstep.fly_to(52.0, 0.0)
    assert status.level == DiagnosticStatus.WARN and problem in status.message
    assert values(status)['state'] == 'following' and values(status)['leg'] == '0'
    assert lockstep.ros.spin(lambda: lockstep.progress)
    assert lockstep.progress[-1][1] == pytest.approx(52.0)  # still along the first path


def test_a_speed_out_of_range_is_rejected(ros):
    harness = Harness(ros, [Parameter('lockstep', value=True),
                            Parameter('path_speed', value=3.0)])  # speed_controller max 2.5
    harness.send_path(path_message(PATH))
    assert harness.node.rejected_paths == 1 and not harness.node.guide.has_path


def test_a_new_path_while_flying_starts_from_the_vehicle_bumplessly(lockstep):
    lockstep.send_path(path_message(PATH))
    for north in (0.0, 12.0, 14.0):
        lockstep.fly_to(north, 0.5)
    lockstep.wait_setpoints(3)
    depth_before = lockstep.setpoints['depth'][-1]
    lockstep.send_path(path_message([(300.0, 14.0, -60.0), (300.0, 300.0, -60.0)]))
    status = lockstep.fly_to(16.0, 0.5, down=23.0)  # 3 m deeper than its set point
    assert values(status)['leg'] == '-1'  # the run-in leg from here to the new first waypoint
    lockstep.wait_setpoints(4)
    assert lockstep.node.accepted_paths == 2
    # The depth ramp starts at the set point flown, the heading turns towards the path.
    assert lockstep.setpoints['depth'][-1] == pytest.approx(depth_before)
    assert lockstep.setpoints['steering'][-1] == pytest.approx(math.pi / 2, abs=0.05)


def test_a_cross_track_error_beyond_the_bound_is_a_warning(lockstep):
    lockstep.send_path(path_message(PATH))
    lockstep.fly_to(0.0, 0.0)  # captured
    status = lockstep.fly_to(12.0, 8.0)
    assert status.level == DiagnosticStatus.WARN and 'beyond' in status.message


def test_the_mission_file_parameter_is_flown_from_the_start(ros):
    harness = Harness(ros, [Parameter('lockstep', value=True),
                            Parameter('mission_file', value='lawnmower.yaml')])
    status = harness.fly_to(0.0, 0.0)
    assert values(status)['mission'] == 'lawnmower' and values(status)['legs'] == '7'


def test_a_bad_mission_file_stops_the_node_with_one_line(ros, tmp_path, capsys):
    with pytest.raises(ParameterError, match='does not exist|not found'):
        GuidanceNode(namespace=ros.ns, context=ros.context, parameter_overrides=[
            Parameter('mission_file', value=str(tmp_path / 'missing.yaml'))])
    bad = tmp_path / 'bad.yaml'
    bad.write_text('waypoints:\n  - {north: 0, east: 0, depth: 500, speed: 1}\n'
                   '  - {north: 9, east: 0, depth: 5, speed: 1}\n')
    assert main(['guidance', '--ros-args', '-r', f'__ns:={ros.ns}', '-p',
                 f'mission_file:={bad}']) == 1
    err = capsys.readouterr().err
    assert 'depth 500.0 m outside' in err and 'Traceback' not in err
    assert len(err.strip().splitlines()) == 1


def test_in_real_time_it_steps_on_its_timer(ros):
    harness = Harness(ros, [Parameter('lockstep', value=False),
                            Parameter('mission_file', value='lawnmower.yaml')])
    harness.probe.publish_state(VehicleState(north=5.0, east=0.0, down=20.0, u=1.54), 0)
    assert ros.spin(lambda: len(harness.setpoints['steering']) >= 2)

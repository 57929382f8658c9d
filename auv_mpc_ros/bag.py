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
Runs as rosbag2 bags (MCAP storage), readable by ``ros2 bag info/play``, Foxglove, PlotJuggler.

The bag is written with the maintained ``rosbags`` library (its Jazzy type store
gives each topic's message definition; the messages are the CDR bytes rclpy
serialises).  Two sources: :class:`BagRecorder`, a node that records the AUV
topics of a namespace as they go by (the launcher's ``--bag``), and
:func:`write_trajectory_bag`, which turns a headless run into the messages the
nodes would have published (``auv_mpc_sim --bag``).  Bag times are sim time in
lockstep and headless runs, so a bag replays at real speed (a recorded message
with a header at its stamp, one without at the latest /clock); wall time otherwise.
"""

import functools
import os
from pathlib import Path
import shutil
import struct
from typing import Dict, Iterator, List, Tuple

from auv_mpc_ros.core.autopilot import AXES
from auv_mpc_ros.core.control_law import StepStatus
from auv_mpc_ros.core.simulation import Trajectory
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

#: Seconds of (sim) time between two /diagnostics arrays of a headless bag.
DIAGNOSTICS_PERIOD = 1.0


def recorded_topics(namespace: str) -> Dict[str, Tuple[type, object]]:
    """
    Return the recorded topics by absolute name: (message type, subscription QoS).

    A logger's depth everywhere (the set points latched too): a lockstep plant does not
    wait for the recorder, which may fall some hundred messages behind on a busy machine
    (with a depth of 10 a bag lost 7 to 19 of 21 instants).
    """
    prefix = qos.checked_namespace(namespace).rstrip('/')
    topics = {f'{prefix}/{qos.ODOM_TOPIC}': (Odometry, qos.LOG_QOS),
              f'{prefix}/{qos.ACTUATORS_TOPIC}': (JointState, qos.LOG_QOS),
              qos.DIAGNOSTICS_TOPIC: (DiagnosticArray, qos.LOG_QOS),
              qos.CLOCK_TOPIC: (Clock, qos.LOG_QOS)}
    latched = qos.reliable(qos.LOG_QOS.depth, qos.SETPOINT_QOS.durability)
    for axis in AXES:
        topics[f'{prefix}/{qos.SETPOINT_TOPICS[axis]}'] = (Float64, latched)
        topics[f'{prefix}/{qos.COMMAND_TOPICS[axis]}'] = (Float64, qos.LOG_QOS)
    return topics


def type_name(message_type: type) -> str:
    """Return the ROS name of a message class, e.g. ``nav_msgs/msg/Odometry``."""
    module = message_type.__module__.split('.')[0]
    return f'{module}/msg/{message_type.__name__}'


class BagFile:
    """
    A rosbag2 folder (``metadata.yaml`` + one ``.mcap`` file) being written.

    :param folder: the bag folder; must not exist yet, except as an empty folder.
    :param topics: message type per absolute topic name.
    """

    def __init__(self, folder: os.PathLike, topics: Dict[str, type]):
        """Open the bag and register one connection per topic."""
        folder = Path(folder)
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()  # rosbags creates the folder itself
        if folder.exists():
            raise FileExistsError(f'--bag {folder}: already exists; give a new folder')
        typestore = get_typestore(Stores.ROS2_JAZZY)
        self.folder = folder
        self._writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections = {topic: self._writer.add_connection(
            topic, type_name(message_type), typestore=typestore)
            for topic, message_type in topics.items()}
        self.messages = 0

    def write(self, topic: str, nanoseconds: int, data: bytes) -> None:
        """Add one serialised (CDR) message of ``topic`` at ``nanoseconds``."""
        self._writer.write(self._connections[topic], int(nanoseconds), data)
        self.messages += 1

    def close(self) -> None:
        """Finish the file and write ``metadata.yaml``."""
        self._writer.close()


def header_stamp(data: bytes) -> int:
    """
    Return the stamp (ns) of a CDR-serialised message that starts with a std_msgs/Header.

    After the 4-byte encapsulation header come the stamp's int32 sec and uint32
    nanosec, in the byte order the encapsulation names (0x0001: little endian).
    """
    order = '<' if data[1] == 1 else '>'
    sec, nanosec = struct.unpack_from(f'{order}iI', data, 4)
    return sec * conversions.NANOSECONDS + nanosec


class BagRecorder(Node):
    """
    Records the AUV topics of a namespace into a :class:`BagFile`, as ``ros2 bag record``.

    :param folder: the bag folder to create.
    :param namespace: namespace of the vehicle's nodes.
    :param sim_time: stamp each message with the latest /clock (lockstep) instead of
        the wall clock.
    """

    def __init__(self, folder: os.PathLike, namespace: str = qos.NAMESPACE,
                 sim_time: bool = False, **kwargs):
        """Open the bag and subscribe (raw: the bytes go to the file as they are)."""
        super().__init__('bag_recorder', namespace=namespace, start_parameter_services=False,
                         **kwargs)
        topics = recorded_topics(namespace)
        self.bag = BagFile(folder, {topic: kind for topic, (kind, _) in topics.items()})
        self._sim_time = sim_time
        self._now = 0
        prefix = qos.checked_namespace(namespace).rstrip('/')
        self._odom_topic = f'{prefix}/{qos.ODOM_TOPIC}'
        #: Header stamp (ns) of the newest odometry recorded (-1: none yet).
        self.odom_stamp = -1
        self._setpoint_topics = {f'{prefix}/{qos.SETPOINT_TOPICS[axis]}' for axis in AXES}
        self._recorded = set()
        #: Topics whose messages start with a std_msgs/Header: their stamp is the bag time.
        self._stamped = {topic for topic, (kind, _) in topics.items()
                         if kind in (Odometry, JointState, DiagnosticArray)}
        for topic, (kind, profile) in topics.items():
            self.create_subscription(kind, topic, functools.partial(self._on_message, topic),
                                     profile, raw=True)

    def missing_setpoints(self) -> List[str]:
        """Return the set-point topics with a publisher and nothing recorded yet."""
        return sorted(topic for topic in self._setpoint_topics - self._recorded
                      if self.count_publishers(topic))

    def _on_message(self, topic: str, data: bytes) -> None:
        self._recorded.add(topic)
        if topic == self._odom_topic:
            self.odom_stamp = max(self.odom_stamp, header_stamp(data))
        if not self._sim_time:
            self.bag.write(topic, self.get_clock().now().nanoseconds, data)
            return
        if topic in self._stamped:
            stamp = header_stamp(data)
        else:
            if topic == qos.CLOCK_TOPIC:
                self._now = conversions.nanoseconds(deserialize_message(data, Clock).clock)
            stamp = self._now
        self.bag.write(topic, stamp, data)

    def destroy_node(self) -> None:
        """Close the bag, then the node."""
        self.bag.close()
        super().destroy_node()


def _trajectory_messages(trajectory: Trajectory,
                         namespace: str) -> Iterator[Tuple[str, int, object]]:
    prefix = qos.checked_namespace(namespace).rstrip('/')
    previous = None
    next_diagnostics = 0.0
    for k, t in enumerate(trajectory.time):
        nanoseconds = round(float(t) * conversions.NANOSECONDS)
        stamp = conversions.time_message(nanoseconds)
        measured = VehicleState.from_array(trajectory.measured[k])
        yield qos.CLOCK_TOPIC, nanoseconds, Clock(clock=stamp)
        yield f'{prefix}/{qos.ODOM_TOPIC}', nanoseconds, conversions.state_to_odometry(
            measured, stamp)
        yield f'{prefix}/{qos.ACTUATORS_TOPIC}', nanoseconds, conversions.actuators_message(
            measured, stamp)
        setpoints = trajectory.setpoints[k]
        for j, axis in enumerate(AXES):
            if previous is None or setpoints[j] != previous[j]:
                yield (f'{prefix}/{qos.SETPOINT_TOPICS[axis]}', nanoseconds,
                       Float64(data=float(setpoints[j])))
            yield (f'{prefix}/{qos.COMMAND_TOPICS[axis]}', nanoseconds,
                   Float64(data=float(trajectory.commands[k, j])))
        previous = setpoints
        if t >= next_diagnostics:
            next_diagnostics += DIAGNOSTICS_PERIOD
            yield qos.DIAGNOSTICS_TOPIC, nanoseconds, _diagnostics(trajectory, k, stamp, prefix)


def _diagnostics(trajectory: Trajectory, k: int, stamp, prefix: str) -> DiagnosticArray:
    statuses = []
    for j, axis in enumerate(AXES):
        status = StepStatus(int(trajectory.status[k, j]))
        statuses.append(DiagnosticStatus(
            level=DiagnosticStatus.WARN if status is StepStatus.FALLBACK else DiagnosticStatus.OK,
            name=f'{prefix}/{axis}_controller', message=status.name.lower(),
            values=[KeyValue(key='status', value=status.name),
                    KeyValue(key='setpoint', value=repr(float(trajectory.setpoints[k, j]))),
                    KeyValue(key='command', value=repr(float(trajectory.commands[k, j])))]))
    array = DiagnosticArray(status=statuses)
    array.header.stamp = stamp
    return array


def write_trajectory_bag(trajectory: Trajectory, folder: os.PathLike,
                         namespace: str = qos.NAMESPACE) -> int:
    """
    Write a headless run as the bag its nodes would have recorded; return the message count.

    Per control instant: /clock, odom and actuators (the measured state),
    the commands, the set points that changed; /diagnostics every
    :data:`DIAGNOSTICS_PERIOD` s.  Stamps and bag times are the sim time.
    """
    topics = {topic: kind for topic, (kind, _) in recorded_topics(namespace).items()}
    bag = BagFile(folder, topics)
    try:
        for topic, nanoseconds, message in _trajectory_messages(trajectory, namespace):
            bag.write(topic, nanoseconds, serialize_message(message))
    except BaseException:
        bag.close()
        shutil.rmtree(bag.folder, ignore_errors=True)  # no half-written bag
        raise
    bag.close()
    return bag.messages

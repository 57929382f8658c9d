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

"""Each node alone on its topics: rates on its clock, lockstep protocol, latching, bad input."""

import math
import subprocess
import sys

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.plant_base import PlantDivergedError
from auv_mpc_ros.core.plants import initial_state, make_plant
from auv_mpc_ros.core.vehicle import Commands, VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from auv_mpc_ros.setpoint_cli import main as setpoint_main
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64
from topic_probe import TopicProbe

NS = 1_000_000_000


class Probe(TopicProbe):
    """The shared probe plus recording subscriptions on any topic."""

    def __init__(self, ros):
        super().__init__(ros)
        self.received = {}

    def record(self, message_type, topic, qos_profile, callback=None):
        log = self.received.setdefault(topic, [])

        def on_message(message):
            log.append(message)
            if callback is not None:
                callback(message)

        self.node.create_subscription(message_type, topic, on_message, qos_profile)
        return log


def controller(ros, axis, **overrides):
    return ros.add(ControllerNode(axis, namespace=ros.ns, context=ros.context,
                                  parameter_overrides=[Parameter(name, value=value)
                                                       for name, value in overrides.items()]))


def plant(ros, **overrides):
    overrides = {'plant': 'linear', **overrides}
    return ros.add(PlantSimulator(namespace=ros.ns, context=ros.context,
                                  parameter_overrides=[Parameter(name, value=value)
                                                       for name, value in overrides.items()]))


def test_controller_publishes_at_5_hz_on_its_sim_clock(ros):
    probe = Probe(ros)
    commands = probe.record(Float64, qos.COMMAND_TOPICS['depth'], qos.reliable(100))
    diagnostics = probe.record(DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS_QOS)
    node = controller(ros, 'depth', use_sim_time=True)
    probe.setpoints['depth'].publish(Float64(data=10.0))
    assert ros.spin(lambda: node.setpoint == 10.0)
    for k in range(41):  # /clock every 0.05 s for 2 s, a fresh state at each tick
        t = k * NS // 20
        probe.clock.publish(Clock(clock=conversions.time_message(t)))
        probe.publish_state(VehicleState(u=1.54), t)
        assert ros.spin(lambda: node.get_clock().now().nanoseconds == t
                        and node.state is not None and node.inputs.stamp == t)
    assert ros.spin(lambda: len(commands) >= 10, timeout=10.0)
    # Nothing more may come: a step taken here goes out after anything the node published
    # before it (one reliable publisher), so an eleventh timer command would be seen.
    sentinel = node.step()
    assert ros.spin(lambda: len(commands) >= 11, timeout=10.0)
    assert len(commands) == 11 and commands[-1].data == sentinel.input
    stamps = sorted({conversions.nanoseconds(d.header.stamp) for d in diagnostics
                     if d.status[0].name.endswith('depth_controller')})
    assert stamps == [k * NS // 5 for k in range(1, 11)]
    assert all(d.status[0].level == DiagnosticStatus.OK for d in diagnostics)


def test_lockstep_controller_steps_once_per_complete_instant(ros):
    probe = Probe(ros)
    commands = probe.record(Float64, qos.COMMAND_TOPICS['speed'], qos.reliable(100))
    node = controller(ros, 'speed', lockstep=True)
    assert node.timer is None
    probe.setpoints['speed'].publish(Float64(data=1.2))
    assert ros.spin(lambda: node.setpoint == 1.2)
    state = VehicleState(u=1.54, thrust=4.0)
    t0 = 10 * NS  # a plant 10 s into its run
    probe.publish_state(state, t0)
    assert ros.spin(lambda: len(commands) == 1)
    probe.publish_state(state, t0)  # the plant repeating an instant it waits on
    probe.odom.publish(conversions.state_to_odometry(state, conversions.time_message(
        t0 + NS // 5)))  # half of the next instant, then the other half
    probe.actuators.publish(conversions.actuators_message(state, conversions.time_message(
        t0 + NS // 5)))
    # Joined: the repeat and the first half were taken before. A step here goes out after
    # every command they could have caused (one reliable publisher): none may be there.
    assert ros.spin(lambda: node.inputs.stamp == t0 + NS // 5)
    sentinel = node.step()
    assert ros.spin(lambda: len(commands) >= 3)
    assert len(commands) == 3 and commands[2].data == sentinel.input
    # The first command moves bumplessly from the actuator's 4 N by at most the rate limit.
    assert abs(commands[0].data - 4.0) <= node.params['limits.input_rate_max']
    # A restarted plant (time back to 0, the instant repeated while the plant waits): the
    # controller resets and steps again once the earlier timeline has persisted.
    assert ros.spin(lambda: probe.publish_state(VehicleState(u=1.54, thrust=2.0), 0)
                    or len(commands) == 4)
    assert abs(commands[3].data - 2.0) <= node.params['limits.input_rate_max']
    assert node.inputs.restarts == 1


def test_latched_setpoint_reaches_a_controller_started_later(ros):
    probe = Probe(ros)
    probe.setpoints['depth'].publish(Float64(data=25.0))
    ros.spin(lambda: False, timeout=0.2)
    node = controller(ros, 'depth')
    assert ros.spin(lambda: node.setpoint == 25.0)


def test_bad_setpoints_are_rejected_and_reported(ros):
    probe = Probe(ros)
    diagnostics = probe.record(DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.DIAGNOSTICS_QOS)
    depth = controller(ros, 'depth')
    steering = controller(ros, 'steering')
    probe.setpoints['depth'].publish(Float64(data=25.0))
    assert ros.spin(lambda: depth.setpoint == 25.0)
    for count, value in enumerate((math.nan, math.inf, -5.0, 150.0), start=1):
        probe.setpoints['depth'].publish(Float64(data=value))  # depth 1: one at a time
        assert ros.spin(lambda: depth.rejected_setpoints == count)
    assert depth.setpoint == 25.0
    probe.setpoints['steering'].publish(Float64(data=7.0))
    assert ros.spin(lambda: steering.setpoint is not None)
    assert steering.setpoint == pytest.approx(7.0 - 2.0 * math.pi)
    probe.publish_state(VehicleState(down=20.0), depth.get_clock().now().nanoseconds)
    assert ros.spin(lambda: depth.state is not None)
    result = depth.step()
    assert result is not None and math.isfinite(result.input)
    assert ros.spin(lambda: any('150' in d.status[0].message for d in diagnostics))
    status = [d.status[0] for d in diagnostics if '150' in d.status[0].message][-1]
    assert status.level == DiagnosticStatus.WARN
    values = {v.key: v.value for v in status.values}
    assert {'solve_time_ms', 'active_constraints', 'state_age_s', 'command', 'status'} <= set(
        values)
    assert values['rejected_setpoints'] == '4'


def test_bad_states_are_ignored(ros):
    probe = Probe(ros)
    node = controller(ros, 'depth')
    message = conversions.state_to_odometry(VehicleState(), conversions.time_message(0))
    message.pose.pose.position.z = math.nan
    probe.odom.publish(message)
    message = conversions.state_to_odometry(VehicleState(), conversions.time_message(0))
    message.pose.pose.orientation.w = 2.0
    probe.odom.publish(message)
    assert ros.spin(lambda: node.inputs.rejected == 2)
    assert node.state is None
    assert node.step() is None  # no state: nothing commanded


def test_plant_lockstep_publishes_each_instant_and_waits_for_commands(ros):
    probe = Probe(ros)
    stamps = []

    def answer(message: Odometry):
        stamp = conversions.nanoseconds(message.header.stamp)
        if stamps and stamps[-1] == stamp:
            return  # a repeat
        stamps.append(stamp)
        for axis, value in (('speed', 6.0), ('steering', 0.05), ('depth', -0.02)):
            probe.command_publishers[axis].publish(Float64(data=value))

    odom = probe.record(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS, answer)
    clock = probe.record(Clock, qos.CLOCK_TOPIC, qos.CLOCK_QOS)
    node = plant(ros, lockstep=True)
    assert ros.spin(lambda: len(stamps) >= 10 and len({c.clock.sec * NS + c.clock.nanosec
                                                      for c in clock}) >= 10)
    assert stamps[:10] == [k * NS // 5 for k in range(10)]
    assert {conversions.nanoseconds(c.clock) for c in clock} >= set(stamps[:10])
    # The same sequence on the core plant: reset, then 0.2 s steps with the commands.
    reference = make_plant(load_params()[PLANT_NODE] | {'plant': 'linear'},
                           load_params()['speed_controller'])
    reference.reset(initial_state(load_params()[PLANT_NODE], reference))
    commands = Commands(thrust=6.0, rudder=0.05, stern_plane=-0.02)
    expected = [reference.measure()] + [reference.step(commands, 0.2) for _ in range(9)]
    first = {}
    for message in odom:
        first.setdefault(conversions.nanoseconds(message.header.stamp), message)
    for k, state in enumerate(expected):
        got = conversions.odometry_to_state(first[k * NS // 5])
        np.testing.assert_allclose(got.to_array()[:12], state.to_array()[:12], atol=1e-12)
    assert node.instant >= 9


def test_plant_lockstep_advances_after_the_timeout(ros):
    probe = Probe(ros)
    odom = probe.record(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
    node = plant(ros, lockstep=True, lockstep_axes=['depth'], lockstep_timeout=0.05)
    assert ros.spin(lambda: node.instant >= 3)
    assert {conversions.nanoseconds(m.header.stamp) for m in odom} >= {0, NS // 5, 2 * NS // 5}


def test_plant_real_time_publishes_odom_in_ros_frames(ros):
    probe = Probe(ros)
    odom = probe.record(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
    node = plant(ros)
    probe.command_publishers['speed'].publish(Float64(data=8.0))
    probe.command_publishers['depth'].publish(Float64(data=math.nan))
    assert ros.spin(lambda: len(odom) >= 5 and node.commands.thrust == 8.0
                    and node.rejected_commands == 1)
    assert node.commands.stern_plane == 0.0  # the actuator held
    message = odom[-1]
    assert (message.header.frame_id, message.child_frame_id) == ('odom', 'base_link')
    stamps = [conversions.nanoseconds(m.header.stamp) for m in odom]
    assert stamps == sorted(stamps)
    assert node.time > 0.0
    state = conversions.odometry_to_state(message)
    assert state.u > 0.0 and message.twist.twist.linear.x == state.u  # FLU x = forward


def test_setpoint_cli_rejects_bad_values(capsys):
    assert setpoint_main(['depth', '-5']) == 1
    assert setpoint_main(['speed', 'nan']) == 1
    assert setpoint_main(['depth', '10', '--deg']) == 1
    assert capsys.readouterr().err.count('auv_mpc_setpoint:') == 3


def test_setpoint_cli_reaches_a_running_controller(ros):
    node = controller(ros, 'steering')
    process = subprocess.Popen(
        [sys.executable, '-m', 'auv_mpc_ros.setpoint_cli', 'heading', '90', '--deg',
         '--namespace', ros.ns, '--timeout', '20', '--linger', '0.5'],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert ros.spin(lambda: node.setpoint is not None, timeout=30.0)
        assert node.setpoint == pytest.approx(math.pi / 2)
        out, _ = process.communicate(timeout=30)
        assert process.returncode == 0 and 'published heading' in out
    finally:
        process.kill()
        process.wait()


def test_a_failing_plant_stops_and_the_node_lives_on(ros):
    probe = Probe(ros)
    odom = probe.record(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS, lambda message: [
        probe.command_publishers[axis].publish(Float64(data=0.0)) for axis in qos.COMMAND_TOPICS])
    diagnostics = probe.record(DiagnosticArray, qos.DIAGNOSTICS_TOPIC, qos.reliable(100))
    node = plant(ros, lockstep=True)

    def diverge(commands, duration):
        raise PlantDivergedError('pitch near 90 deg')

    node.plant.step = diverge
    assert ros.spin(lambda: node.stopped)
    assert node.instant == 0
    # Nothing more is published, no exception escaped: checked between two of the plant's
    # periodic stopped statuses (1 s apart), over which its 50 Hz watchdog ran on.
    name = node.get_fully_qualified_name()

    def stopped_statuses() -> int:
        return sum(1 for array in diagnostics for status in array.status
                   if status.name == name and status.level == DiagnosticStatus.ERROR)

    assert ros.spin(lambda: stopped_statuses() >= 2, timeout=30.0)
    count, seen = len(odom), stopped_statuses()
    assert ros.spin(lambda: stopped_statuses() > seen, timeout=30.0)
    assert len(odom) == count and node.instant == 0

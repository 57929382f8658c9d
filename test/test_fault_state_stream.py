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
Attacks on the state stream and the set-point path (issues 12 and 13), node by node.

Late duplicates, future stamps, implausible or mis-framed states, a second
plant, a dead controller, run-time clock and limit changes, volatile and
wrong-type set-point publishers.  As in test_fault_injection.py, controllers
with ``use_sim_time`` are stepped by the test one control instant at a time.
"""

import math

from auv_mpc_ros.core.control_law import StepStatus
from auv_mpc_ros.core.failsafe import Failsafe
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Log
import rclpy
from rclpy.parameter import Parameter
from std_msgs.msg import Float64, String
from test_fault_injection import controller, NS
from topic_probe import RecordingProbe, values

MS = NS // 1000


def hold_depth(ros, probe, node, depth=10.0):
    probe.setpoints['depth'].publish(Float64(data=depth))
    assert ros.spin(lambda: node.setpoint == depth)


def test_late_duplicates_are_dropped_and_never_reset_the_controller(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    rate = node.params['limits.input_rate_max']
    previous, commands = None, []
    for k in range(12):
        t = 10 * NS + k * NS // 5
        state = VehicleState(u=1.54, down=9.0 + 0.01 * k, stern_plane=0.01 * k)
        probe.feed(node, state, t)
        if previous is not None:  # a copy of the previous message, 30 ms late
            probe.publish_state(previous, t - NS // 5)
            assert ros.spin(lambda: node.inputs.dropped >= 2 * k)
        result, command, status = probe.step(node, 'depth')
        assert node.inputs.stamp == t and node.state.down == state.down  # never the copy
        assert result.status is not StepStatus.FALLBACK and node.failsafe.active is None
        commands.append(command)
        previous = state
    assert node.inputs.restarts == 0 and node.inputs.dropped == 22
    assert all(abs(b - a) <= rate + 1e-12 for a, b in zip(commands, commands[1:]))
    assert values(probe.statuses[-1])['dropped_states'] == '22'
    assert probe.logged(node, Log.WARN, 'is older than the newest state')


def test_one_future_stamped_pair_does_not_cancel_the_stale_state_failsafe(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    state = VehicleState(u=1.54, down=10.0)
    probe.feed(node, state, 10 * NS)
    probe.step(node, 'depth')
    probe.set_clock(node, 13 * NS)  # the plant died 3 s ago
    assert probe.step(node, 'depth')[2].level == DiagnosticStatus.ERROR
    assert node.failsafe.active is Failsafe.STALE
    probe.publish_state(VehicleState(u=1.54, down=10.0), 13 * NS + 3600 * NS)  # now + 1 h
    assert ros.spin(lambda: node.inputs.rejected == 2)
    result, command, status = probe.step(node, 'depth')
    assert node.failsafe.active is Failsafe.STALE and status.level == DiagnosticStatus.ERROR
    assert values(status)['state_age_s'] == '3.000'
    assert 'ahead of the clock' in status.message or probe.logged(
        node, Log.WARN, 'ahead of the clock')


def test_implausible_finite_states_are_rejected_like_nan_ones(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    good = VehicleState(u=1.54, down=10.0, stern_plane=0.02, thrust=4.0)
    probe.feed(node, good, NS)
    stamp = conversions.time_message(NS + NS // 5)
    fast = conversions.state_to_odometry(VehicleState(u=1e6, down=10.0), stamp)
    probe.odom.publish(fast)  # the twist of 1e6 m/s
    fins = conversions.actuators_message(VehicleState(stern_plane=1000.0, thrust=4.0), stamp)
    probe.actuators.publish(fins)  # and fins at 1000 rad
    assert ros.spin(lambda: node.inputs.rejected == 2)
    assert (node.state.u, node.state.stern_plane) == (good.u, good.stern_plane)
    probe.set_clock(node, NS + NS // 5)
    result, command, status = probe.step(node, 'depth')
    assert status.level == DiagnosticStatus.WARN and 'implausible state' in status.message
    assert abs(command - good.stern_plane) <= node.params['limits.input_rate_max'] + 1e-12
    assert probe.logged(node, Log.WARN, 'implausible state: ')


def test_odometry_in_the_wrong_frame_is_rejected(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'steering')
    message = conversions.state_to_odometry(VehicleState(u=1.5), conversions.time_message(0))
    message.header.frame_id = 'map'
    probe.odom.publish(message)
    assert ros.spin(lambda: node.inputs.rejected == 1)
    assert node.state is None and 'odometry frames' in node.inputs.problem
    assert probe.logged(node, Log.WARN, "('map', 'base_link'), expected ('odom', 'base_link')")


def test_a_second_state_publisher_is_an_error_and_a_failsafe(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    probe.feed(node, VehicleState(u=1.54, down=10.0), NS)
    node.graph.check()
    assert probe.step(node, 'depth')[2].level == DiagnosticStatus.OK
    intruder = ros.add(rclpy.create_node('second_plant', namespace=ros.ns, context=ros.context))
    publisher = intruder.create_publisher(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
    assert ros.spin(lambda: node.count_publishers(node.resolve_topic_name('odom')) == 2)
    node.graph.check()
    probe.feed(node, VehicleState(u=1.54, down=10.0), 2 * NS)
    result, command, status = probe.step(node, 'depth')
    assert node.failsafe.active is Failsafe.PUBLISHERS and status.level == DiagnosticStatus.ERROR
    assert '2 publishers on' in status.message and 'second_plant' in status.message
    assert probe.logged(node, Log.ERROR, 'failsafe (more than one state publisher)')
    intruder.destroy_publisher(publisher)
    assert ros.spin(lambda: node.count_publishers(node.resolve_topic_name('odom')) == 1)
    node.graph.check()
    probe.feed(node, VehicleState(u=1.54, down=10.0), 3 * NS)
    assert probe.step(node, 'depth')[2].level == DiagnosticStatus.OK
    assert node.failsafe.active is None


def test_every_command_keeps_the_rate_limit_whatever_the_state_does(ros):
    # Two vehicles' states mixed (the issue's second plant), envelope failsafes entered
    # and left, a restart of the clock: consecutive commands never step above the limit.
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    rate = node.params['limits.input_rate_max']
    ours = VehicleState(u=1.54, down=10.0, stern_plane=0.2)
    theirs = VehicleState(u=1.54, down=40.0, pitch=0.6, stern_plane=-0.2)
    commands = []
    for k in range(1, 25):
        probe.feed(node, ours if k % 3 else theirs, k * NS // 5)
        if k == 12:
            node.controller.reset()  # as after a restart: bumpless from the actuator
        commands.append(probe.step(node, 'depth')[1])
    assert node.failsafe.entries >= 2  # the envelope failsafe was entered and left
    steps = [abs(b - a) for a, b in zip(commands, commands[1:])]
    assert max(steps) <= rate + 1e-12, steps


def test_use_sim_time_is_refused_at_run_time_and_the_node_flies_on(ros):
    probe = RecordingProbe(ros)
    node = ros.add(ControllerNode('speed', namespace=ros.ns, context=ros.context))
    result = node.set_parameters([Parameter('use_sim_time', value=True)])[0]
    assert not result.successful and 'use_sim_time cannot change' in result.reason
    assert node.get_parameter('use_sim_time').value is False
    probe.setpoints['speed'].publish(Float64(data=1.5))
    clock = node.get_clock()
    assert ros.spin(lambda: probe.publish_state(VehicleState(u=1.4), clock.now().nanoseconds)
                    or len(probe.commands['speed']) >= 3)


def test_the_plant_applies_the_vehicle_failsafe_when_a_controller_goes_silent(ros):
    probe = RecordingProbe(ros)
    plant = ros.add(PlantSimulator(namespace=ros.ns, context=ros.context, parameter_overrides=[
        Parameter('plant', value='linear'), Parameter('command_stale_periods', value=2.0)]))
    sent = {'speed': 6.0, 'steering': 0.05, 'depth': 0.06}

    def command(axes):
        for axis in axes:
            probe.command_publishers[axis].publish(Float64(data=sent[axis]))
        return False

    start = plant.time
    assert ros.spin(lambda: command(sent) or plant.time > start + 0.5)
    assert not plant.command_watch.stale_axes and plant.applied_commands().stern_plane == 0.06
    # The depth controller dies; the others keep commanding.
    assert ros.spin(lambda: command(['speed', 'steering'])
                    or plant.command_watch.stale_axes == ['depth'])
    applied = plant.applied_commands()
    assert (applied.thrust, applied.rudder, applied.stern_plane) == (0.0, 0.0, -0.1)
    name = plant.get_fully_qualified_name()
    assert ros.spin(lambda: any(s.name == name and s.level == DiagnosticStatus.ERROR
                                and 'cmd/stern_plane' in s.message for s in probe.statuses))
    assert probe.logged(plant, Log.ERROR, "no command on ['cmd/stern_plane'] for more than")
    assert ros.spin(lambda: command(sent) or not plant.command_watch.stale_axes)
    assert probe.logged(plant, Log.INFO, 'vehicle failsafe over')
    assert plant.applied_commands().stern_plane == 0.06


def test_the_lockstep_plant_says_which_axis_it_waits_for(ros):
    probe = RecordingProbe(ros)
    plant = ros.add(PlantSimulator(namespace=ros.ns, context=ros.context, parameter_overrides=[
        Parameter('plant', value='linear'), Parameter('lockstep', value=True),
        Parameter('lockstep_axes', value=['depth'])]))
    assert probe.logged(plant, Log.WARN, "lockstep: waiting for the command of ['depth']")


def test_a_volatile_setpoint_publisher_is_heard_and_counted_once(ros):
    # `ros2 topic pub --once` (volatile, gone 0.1 s later) must reach the controller.
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    publisher = probe.node.create_publisher(Float64, qos.SETPOINT_TOPICS['depth'], qos.reliable(1))
    assert ros.spin(lambda: publisher.get_subscription_count() >= 1)
    publisher.publish(Float64(data=12.0))
    probe.node.destroy_publisher(publisher)
    assert ros.spin(lambda: node.setpoint == 12.0)
    # A latched publisher reaches both subscriptions: its bad sample is counted once.
    probe.setpoints['depth'].publish(Float64(data=math.nan))
    probe.setpoints['depth'].publish(Float64(data=20.0))
    assert ros.spin(lambda: node.setpoint == 20.0)
    assert node.rejected_setpoints in (0, 1)  # depth 1: the NaN may be overwritten unseen


def test_without_a_setpoint_the_controller_holds_the_current_output_and_flies(ros):
    probe = RecordingProbe(ros)
    setpoints = probe.setpoints['depth']
    probe.node.destroy_publisher(setpoints)  # the set-point publisher has gone
    node = ros.add(ControllerNode('depth', namespace=ros.ns, context=ros.context))
    clock = node.get_clock()
    state = VehicleState(u=1.54, down=12.25)
    assert ros.spin(lambda: probe.publish_state(state, clock.now().nanoseconds)
                    or len(probe.commands['depth']) >= 2, timeout=20.0)
    assert node.setpoint == 12.25 and node.setpoint_input.source == 'held'
    assert probe.logged(node, Log.WARN, 'no set point and no publisher on ') and probe.logged(
        node, Log.WARN, 'holding the current depth 12.25')
    probe.setpoints['depth'] = probe.node.create_publisher(
        Float64, qos.SETPOINT_TOPICS['depth'], qos.SETPOINT_QOS)
    hold_depth(ros, probe, node, 15.0)  # a set point when it comes wins
    assert node.setpoint_input.source == 'topic'


def test_while_a_setpoint_publisher_is_there_the_controller_waits_for_its_sample(ros):
    # Across processes a latched set point can take seconds: no held output meanwhile.
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth', **{'failsafe.setpoint_wait': 0.0})
    assert ros.spin(lambda: node.count_publishers(node.setpoint_input.topic) >= 1)
    probe.feed(node, VehicleState(u=1.54, down=3.0), NS)
    assert node.step() is None and node.setpoint is None
    hold_depth(ros, probe, node, 8.0)
    assert node.setpoint_input.source == 'topic'


def test_setpoint_max_below_the_held_setpoint_is_refused_with_the_reason(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node, 10.0)
    probe.feed(node, VehicleState(u=1.54, down=10.0), NS)
    result = node.set_parameters([Parameter('setpoint.max', value=5.0)])[0]
    assert not result.successful
    assert 'set point in force, 10.0' in result.reason and '[0.0, 5.0]' in result.reason
    assert node.params['setpoint.max'] == 100.0
    assert node.set_parameters([Parameter('setpoint.max', value=50.0)])[0].successful
    assert node.controller.setpoint_range == (0.0, 50.0)


def test_heading_beyond_two_pi_warns_and_wrong_type_publishers_are_reported(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'steering')
    probe.setpoints['steering'].publish(Float64(data=100.0))  # degrees typed as radians
    assert ros.spin(lambda: node.setpoint is not None)
    assert probe.logged(node, Log.WARN, 'heading set point 100.0 rad is more than 2 pi')
    # A String publisher elsewhere (its own participant: DDS refuses two types in one).
    context = rclpy.context.Context()
    rclpy.init(context=context)
    other = rclpy.create_node('typo', namespace=ros.ns, context=context)
    try:
        other.create_publisher(String, qos.SETPOINT_TOPICS['steering'], qos.reliable(1))
        assert ros.spin(lambda: any(p.node_name == 'typo' for p in
                                    node.get_publishers_info_by_topic(node.setpoint_input.topic)))
        node.graph.check()
        probe.feed(node, VehicleState(u=1.54), NS)
        status = probe.step(node, 'steering')[2]
        assert status.level == DiagnosticStatus.WARN and 'std_msgs/msg/String' in status.message
        assert 'more than 2 pi' in status.message and '/typo' in status.message
    finally:
        other.destroy_node()
        rclpy.shutdown(context=context)


def test_a_rejected_setpoint_warning_decays(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    probe.setpoints['depth'].publish(Float64(data=500.0))
    assert ros.spin(lambda: node.rejected_setpoints == 1)
    probe.feed(node, VehicleState(u=1.54, down=10.0), NS)
    status = probe.step(node, 'depth')[2]
    assert status.level == DiagnosticStatus.WARN and 'rejected set point 500.0' in status.message
    problem, seen = node.setpoint_input._problem
    node.setpoint_input._problem = (problem, seen - 5.0)  # as if 5 s had passed
    probe.feed(node, VehicleState(u=1.54, down=10.0), NS + NS // 5)
    status = probe.step(node, 'depth')[2]
    assert status.level == DiagnosticStatus.OK and 'rejected' not in status.message


def test_a_lockstep_controller_without_a_setpoint_holds_the_output_while_the_plant_waits(ros):
    probe = RecordingProbe(ros)
    probe.node.destroy_publisher(probe.setpoints['depth'])
    node = ros.add(ControllerNode('depth', namespace=ros.ns, context=ros.context,
                                  parameter_overrides=[Parameter('lockstep', value=True)]))
    state = VehicleState(u=1.54, down=7.5)
    # The plant repeats the instant while it waits for the command.
    assert ros.spin(lambda: probe.publish_state(state, 0) or len(probe.commands['depth']) >= 1,
                    timeout=20.0)
    assert node.setpoint == 7.5 and node.setpoint_input.source == 'held'
    assert probe.logged(node, Log.WARN, 'holding the current depth 7.5')


def test_state_age_counts_from_the_arrival_too(ros):
    # A plant whose clock runs 0.15 s ahead (within the tolerance) dies: by its stamp the
    # state is 1.95 s old, by its arrival 2.1 s: the failsafe, not a hold.
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    hold_depth(ros, probe, node)
    probe.set_clock(node, 10 * NS)
    probe.publish_state(VehicleState(u=1.54, down=10.0), 10 * NS + 150 * MS)
    assert ros.spin(lambda: node.inputs.stamp == 10 * NS + 150 * MS)
    probe.set_clock(node, 12 * NS + 100 * MS)
    result, command, status = probe.step(node, 'depth')
    assert node.failsafe.active is Failsafe.STALE and status.level == DiagnosticStatus.ERROR
    assert values(status)['state_age_s'] == '2.100'

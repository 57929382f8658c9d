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
Fault injection on the ROS nodes: what each fault makes them command, report and log.

Every test records the commands on the topics, the /diagnostics statuses and
the /rosout log of the node under test.  Controllers run with
``use_sim_time`` and their timer cancelled, so the test sets the clock and
calls :meth:`ControllerNode.step` itself (what the timer would do), one
control instant at a time.
"""

import itertools
import math
import os

from auv_mpc_ros import launcher
from auv_mpc_ros.core import qp
from auv_mpc_ros.core.config import default_params_file
from auv_mpc_ros.core.control_law import StepStatus
from auv_mpc_ros.core.failsafe import Failsafe
from auv_mpc_ros.core.vehicle import Setpoints, VehicleState
from auv_mpc_ros.nodes import conversions
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.controller_params import check_controller_params
from auv_mpc_ros.nodes.node_process import spin_until
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from diagnostic_msgs.msg import DiagnosticStatus
import pytest
from rcl_interfaces.msg import Log
import rclpy
from rclpy.parameter import Parameter
from std_msgs.msg import Float64
from topic_probe import RecordingProbe, values

_namespaces = itertools.count()
NS = 1_000_000_000


def controller(ros, axis, **overrides):
    node = ros.add(ControllerNode(
        axis, namespace=ros.ns, context=ros.context,
        parameter_overrides=[Parameter('use_sim_time', value=True)] + [
            Parameter(name, value=value) for name, value in overrides.items()]))
    node.timer.cancel()  # the test steps it
    return node


def reference_command(node, state: VehicleState, previous_input: float) -> float:
    """First command of a freshly reset controller with the node's params."""
    reference = check_controller_params(node.axis, node.params)
    reference.reset(previous_input)
    return reference.step(state, node.setpoint).input


def test_stale_state_holds_then_moves_to_the_failsafe_then_resumes_bumplessly(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    rate = node.params['limits.input_rate_max']
    failsafe = node.params['failsafe.command']
    assert failsafe < 0.0  # rise: a negative stern plane pitches the nose up
    assert node.params['failsafe.hold_periods'] == 3.0
    assert node.params['failsafe.stale_periods'] == 10.0
    probe.setpoints['depth'].publish(Float64(data=10.0))
    assert ros.spin(lambda: node.setpoint == 10.0)
    state = VehicleState(u=1.54, down=5.0, stern_plane=0.2)
    probe.feed(node, state, 10 * NS)
    result, command, status = probe.step(node, 'depth')
    assert result.status is not StepStatus.FALLBACK and command == result.input
    assert status.level == DiagnosticStatus.OK and values(status)['mode'] == 'control'
    # No new state: still under control up to 3 periods (a scheduling stall) ...
    probe.set_clock(node, 10 * NS + 3 * NS // 5)
    _, controlled, status = probe.step(node, 'depth')
    assert status.level == DiagnosticStatus.OK
    # ... then the last command is held (WARN) up to 10 periods ...
    for t in (10 * NS + 4 * NS // 5, 12 * NS):
        probe.set_clock(node, t)
        result, command, status = probe.step(node, 'depth')
        assert command == controlled and result.status is StepStatus.FALLBACK
        assert status.level == DiagnosticStatus.WARN and values(status)['mode'] == 'control'
        assert 'holding the last command' in status.message
    assert probe.logged(node, Log.WARN, 'holding the last command: no valid state for 0.80 s')
    # ... and beyond, the failsafe (ERROR), reached at the rate limit.
    moves = [controlled]
    for k in range(1, 6):
        probe.set_clock(node, 12 * NS + k * NS // 5)
        result, command, status = probe.step(node, 'depth')
        assert result.status is StepStatus.FALLBACK
        assert status.level == DiagnosticStatus.ERROR and values(status)['mode'] == 'failsafe'
        assert abs(command - moves[-1]) <= rate + 1e-12
        moves.append(command)
    assert moves[-1] == failsafe and moves[1] != failsafe  # 0.2 -> -0.1 takes 3 moves
    assert 'no valid state for 2.20 s' in probe.statuses[-1].message or any(
        'no valid state for 2.20 s' in s.message for s in probe.statuses)
    assert node.failsafe.active is Failsafe.STALE and node.failsafe.entries == 1
    assert probe.logged(node, Log.ERROR, 'failsafe (stale state)')
    # Invalid states do not count as state: the failsafe holds.
    bad = conversions.state_to_odometry(state, conversions.time_message(13 * NS))
    bad.twist.twist.linear.x = math.inf
    probe.odom.publish(bad)
    assert ros.spin(lambda: node.inputs.rejected == 1)
    probe.set_clock(node, 13 * NS)
    _, command, status = probe.step(node, 'depth')
    assert command == failsafe and status.level == DiagnosticStatus.ERROR
    assert values(status)['rejected_states'] == '1'
    assert probe.logged(node, Log.WARN, 'ignored odom message')
    # A valid state again: MPC control from the failsafe command, memory reset.
    back = VehicleState(u=1.4, down=5.5, pitch=0.05, stern_plane=-0.08)
    probe.feed(node, back, 14 * NS)
    result, command, status = probe.step(node, 'depth')
    assert node.failsafe.active is None and values(status)['mode'] == 'control'
    assert status.level == DiagnosticStatus.OK
    assert abs(command - failsafe) <= rate + 1e-12
    assert command == reference_command(node, back, failsafe)
    assert probe.logged(node, Log.INFO, 'MPC control resumed')


def test_the_5_hz_timer_flies_into_the_failsafe_when_the_states_stop(ros):
    # Real time, the node's own timer: states at 20 Hz, then none.
    probe = RecordingProbe(ros)
    node = ros.add(ControllerNode('depth', namespace=ros.ns, context=ros.context))
    probe.setpoints['depth'].publish(Float64(data=10.0))
    clock = node.get_clock()
    state = VehicleState(u=1.54, down=9.0)
    deadline = clock.now().nanoseconds + 2 * NS
    while clock.now().nanoseconds < deadline:
        probe.publish_state(state, clock.now().nanoseconds)
        ros.spin(lambda: False, timeout=0.05)
    assert node.failsafe.active is None and len(probe.commands['depth']) >= 5
    count = len(probe.commands['depth'])
    assert ros.spin(lambda: node.failsafe.active is Failsafe.STALE, timeout=10.0)
    failsafe = node.params['failsafe.command']
    assert ros.spin(lambda: probe.commands['depth'][-1].data == failsafe, timeout=10.0)
    assert len(probe.commands['depth']) > count
    name = node.get_fully_qualified_name()
    assert ros.spin(lambda: [s.level for s in probe.statuses if s.name == name][-1]
                    == DiagnosticStatus.ERROR)
    # The last command was held (WARN) before the failsafe (ERROR).
    held = [values(s)['command'] for s in probe.statuses
            if s.name == name and 'holding the last command' in s.message]
    assert held and len(set(held)) == 1
    assert all(s.level == DiagnosticStatus.WARN for s in probe.statuses
               if s.name == name and 'holding' in s.message)


def test_a_controller_that_never_hears_its_plant_says_so_in_the_log(ros):
    probe = RecordingProbe(ros)
    node = ros.add(ControllerNode('depth', namespace=ros.ns, context=ros.context))
    probe.setpoints['depth'].publish(Float64(data=10.0))
    assert probe.logged(node, Log.WARN, 'no state after')
    assert node.state is None and not probe.commands['depth']
    line = [log.msg for log in probe.logs if 'no state after' in log.msg][-1]
    assert f'{ros.ns}/odom has 1 publisher(s)' in line  # the probe's, silent


def test_bad_states_are_counted_and_reported_warn_until_a_good_one(ros):
    probe = RecordingProbe(ros)
    node = controller(ros, 'steering')
    probe.setpoints['steering'].publish(Float64(data=0.5))
    good = VehicleState(u=1.54, yaw=0.4, rudder=0.01)
    probe.feed(node, good, NS)
    stamp = conversions.time_message(NS + NS // 5)
    bad = conversions.state_to_odometry(good, stamp)
    bad.pose.pose.orientation.w = 0.5  # not a unit quaternion
    probe.odom.publish(bad)
    joints = conversions.actuators_message(good, stamp)
    joints.position[0] = math.nan
    probe.actuators.publish(joints)
    assert ros.spin(lambda: node.inputs.rejected == 2)
    probe.set_clock(node, NS + NS // 5)
    result, command, status = probe.step(node, 'steering')
    assert command == result.input and math.isfinite(command)  # from the last good state
    assert status.level == DiagnosticStatus.WARN and values(status)['rejected_states'] == '2'
    # The newest rejection is reported; the log (throttled) has the first one.
    assert 'message (2 so far)' in status.message and (
        'not a unit quaternion' in status.message or 'non-finite' in status.message)
    assert probe.logged(node, Log.WARN, 'message (1 so far)')
    probe.feed(node, good, NS + 2 * NS // 5)
    assert probe.step(node, 'steering')[2].level == DiagnosticStatus.OK


def test_solver_failure_falls_back_counts_and_warns(ros, monkeypatch):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    probe.setpoints['depth'].publish(Float64(data=60.0))  # far, and nosing down at the pitch
    # limit (below): the pitch limit is active, so every step solves the QP
    assert ros.spin(lambda: node.setpoint == 60.0)

    def broken(*args, **kwargs):
        raise RuntimeError('injected solver fault')

    monkeypatch.setattr(qp.daqp, 'solve', broken)
    limits = (node.params['limits.input_min'], node.params['limits.input_max'])
    previous = 0.0
    for k in range(1, 4):
        probe.feed(node, VehicleState(u=1.54, down=1.0, pitch=-0.34, q=-0.05,
                                      stern_plane=previous), k * NS // 5)
        result, command, status = probe.step(node, 'depth')
        assert result.status is StepStatus.FALLBACK and command == result.input
        assert limits[0] <= command <= limits[1]
        assert abs(command - previous) <= node.params['limits.input_rate_max'] + 1e-12
        assert status.level == DiagnosticStatus.WARN
        assert 'QP solver failed' in status.message
        assert values(status)['fallbacks'] == str(k)
        previous = command
    assert node.fallbacks == 3 and node.failsafe.active is None
    assert probe.logged(node, Log.WARN, 'MPC fallback (1 so far): QP solver failed')


@pytest.mark.parametrize('field, outside, hysteresis, inside', [
    ('pitch', 0.6, 0.47, 0.40),    # abort 0.5236 rad, back below 0.5236 - 0.0873
    ('pitch', -0.6, -0.47, -0.40),
    ('down', 106.0, 104.0, 102.5),  # abort below 100 + 5 m, back above 105 - 2 m
])
def test_envelope_protection_latches_with_hysteresis(ros, field, outside, hysteresis, inside):
    probe = RecordingProbe(ros)
    node = controller(ros, 'depth')
    steering = controller(ros, 'steering')
    failsafe = node.params['failsafe.command']
    for axis, value in (('depth', 100.0), ('steering', 0.0)):
        probe.setpoints[axis].publish(Float64(data=value))
    assert ros.spin(lambda: node.setpoint == 100.0 and steering.setpoint == 0.0)
    trace = []
    for k, value in enumerate((outside, hysteresis, inside), start=1):
        state = VehicleState(**{'u': 1.54, 'down': 100.0, 'stern_plane': failsafe,
                                field: value})
        probe.feed(node, state, k * NS)
        assert ros.spin(lambda: steering.inputs.stamp == k * NS)
        trace.append(probe.step(node, 'depth'))
        # The envelope is the depth axis' business: steering flies on.
        _, _, steering_status = probe.step(steering, 'steering')
        assert steering_status.level == DiagnosticStatus.OK
    (_, first, entry), (_, second, held), (result, third, resumed) = trace
    assert first == second == failsafe
    assert entry.level == held.level == DiagnosticStatus.ERROR
    assert 'failsafe' in entry.message and ('pitch' if field == 'pitch' else 'depth') in \
        entry.message
    assert probe.logged(node, Log.ERROR, 'failsafe (outside the envelope)')
    assert resumed.level != DiagnosticStatus.ERROR and node.failsafe.active is None
    assert abs(third - failsafe) <= node.params['limits.input_rate_max'] + 1e-12
    assert node.failsafe.entries == 1


def test_time_going_back_resets_the_controller_and_the_timer_goes_on(ros):
    probe = RecordingProbe(ros)
    node = ros.add(ControllerNode('speed', namespace=ros.ns, context=ros.context,
                                  parameter_overrides=[Parameter('use_sim_time', value=True)]))
    probe.setpoints['speed'].publish(Float64(data=2.0))
    assert ros.spin(lambda: node.setpoint == 2.0)
    for k in range(5, 16):  # 5 s .. 7 s of a first run, 0.2 s apart
        probe.feed(node, VehicleState(u=1.5, thrust=6.0), k * NS // 5)
    assert ros.spin(lambda: len(probe.commands['speed']) >= 9)
    ros.spin(lambda: False, timeout=0.3)  # the clock stands still: no more commands
    assert node.controller.controller.previous_input is not None
    # The plant restarts: /clock and the state stamps go back to 0, the thrust to 1 N.
    count = len(probe.commands['speed'])
    probe.set_clock(node, 0)
    assert probe.logged(node, Log.WARN, 'clock went back by 3.000 s: plant restarted, '
                        'controller reset')
    assert node.state is None and node.step() is None  # no state from the old run is used
    for k in range(0, 6):
        probe.feed(node, VehicleState(u=1.0, thrust=1.0), k * NS // 5)
    assert ros.spin(lambda: len(probe.commands['speed']) >= count + 4)
    first = probe.commands['speed'][count].data
    # Bumpless from the restarted actuator (1 N), not from the old run's ~8 N.
    assert abs(first - 1.0) <= node.params['limits.input_rate_max'] + 1e-12
    assert node.failsafe.active is None


def test_restarted_controller_reacquires_the_latched_setpoint_bumplessly():
    context = rclpy.context.Context()
    rclpy.init(context=context)
    scenario = launcher.held_scenario(Setpoints(speed=1.54, heading=0.0, depth=0.0),
                                      Setpoints(speed=1.54, heading=0.0, depth=20.0), 60.0)
    namespace = f'/test_fault_{os.getpid()}_{next(_namespaces)}'
    nodes, executor = launcher.compose(context, default_params_file(), scenario, True,
                                       'linear', namespace, 301)
    mission, plant = nodes['mission'], nodes[PLANT_NODE]
    try:
        assert spin_until(executor, lambda: mission.complete >= 50, 30.0)
        depth_at_restart = plant.plant.state.down
        old = nodes['depth_controller']
        executor.remove_node(old)
        old.destroy_node()
        new = ControllerNode(
            'depth', namespace=namespace, context=context,
            cli_args=['--ros-args', '--params-file', str(default_params_file())],
            parameter_overrides=launcher.node_overrides(
                scenario, True, default_params_file(), 'linear')['depth_controller'])
        nodes['depth_controller'] = new
        first = []
        step = new.step

        def recording_step():
            result = step()
            if not first:
                first.append((new.state.stern_plane, result))
            return result

        new.step = recording_step
        executor.add_node(new)
        assert spin_until(executor, lambda: mission.complete >= 150, 60.0)
        # The mission published depth 20 once, at t = 0: the new node has it from the
        # transient-local history; its first command moves from the actuator by <= rate.
        assert new.setpoint == 20.0
        actuator, result = first[0]
        assert result is not None and result.status is not StepStatus.FALLBACK
        assert abs(result.input - actuator) <= new.params['limits.input_rate_max'] + 1e-12
        assert plant.instant >= 150 and not plant.stopped
        assert depth_at_restart + 5.0 < plant.plant.state.down < 20.5  # diving on to 20 m
    finally:
        launcher.close(executor, nodes)
        rclpy.shutdown(context=context)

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
Floods: 1 kHz of set points neither stall the 5 Hz loop nor grow memory; state copies do no harm.

Runs :func:`flood` of ``bench/bench_setpoint_flood.py`` (which runs it for 10 s
and prints the figures) for 3 s: a flooder process publishes valid and invalid
set points at 1 kHz per topic while the three controllers run in real time here.
"""

import os
import signal
import subprocess
import sys

from bench_modules import BENCH, load_bench


def test_a_setpoint_flood_does_not_stall_the_control_loop_or_grow_memory():
    bench = load_bench('bench_setpoint_flood')
    figures = bench.flood(3.0, 1000.0, f'/test_flood_{os.getpid()}', min_flooded=10)
    for axis, count in figures.commands.items():
        # The loop keeps commanding in the flood: ten commands each with flood traffic since
        # the one before (waited for, 60 s at most; a stalled loop never gets there), at most
        # one per period of the node clock (a set point never triggers a step), the flood's
        # valid set points taken and its bad ones rejected.
        assert figures.flooded_commands[axis] >= 10, (axis, figures)
        assert 0 < count <= figures.expected_commands + 1, (axis, figures)
        assert figures.rejected[axis] > 0 and figures.accepted[axis] > 0, (axis, figures)
    # Depth-1 subscriptions and throttled logs: nothing piles up (traced bytes, 2nd half).
    assert figures.memory_growth < 256 * 1024, figures


def test_late_duplicate_and_future_state_copies_leave_the_vehicle_at_its_depth():
    bench = load_bench('bench_setpoint_flood')
    figures = bench.state_flood(4.0, f'/test_state_flood_{os.getpid()}')
    assert min(figures.copies.values()) > 0, figures  # every kind of copy went out
    for axis in figures.dropped:
        # Dropped (duplicates, late and stale copies) and rejected (an hour ahead), counted;
        # never a reset storm, never a failsafe.
        assert figures.dropped[axis] > 0 and figures.rejected[axis] > 0, (axis, figures)
        assert figures.restarts[axis] == 0 and figures.failsafe_entries[axis] == 0, figures
    assert figures.worst_depth_error < 0.2 and figures.worst_pitch < 0.1, figures


def test_a_relay_process_republishing_the_state_late_is_a_failsafe_not_a_reset_storm(ros):
    # The attack over DDS: another process republishes the odometry 30 ms late.
    from auv_mpc_ros.core.failsafe import Failsafe
    from auv_mpc_ros.core.vehicle import VehicleState
    from auv_mpc_ros.nodes.controller_node import ControllerNode
    from std_msgs.msg import Float64
    from topic_probe import TopicProbe
    probe = TopicProbe(ros)
    node = ros.add(ControllerNode('depth', namespace=ros.ns, context=ros.context))
    commands = []
    probe.node.create_subscription(Float64, 'cmd/stern_plane',
                                   lambda message: commands.append(message.data), 100)
    probe.setpoints['depth'].publish(Float64(data=10.0))
    clock = node.get_clock()
    state = VehicleState(u=1.54, down=9.5, stern_plane=0.05)

    def fly(predicate):
        return lambda: probe.publish_state(state, clock.now().nanoseconds) or predicate()

    assert ros.spin(fly(lambda: len(commands) >= 3))
    relay = subprocess.Popen([sys.executable, str(BENCH / 'bench_setpoint_flood.py'), '--relay',
                              ros.ns])
    try:
        assert ros.spin(fly(lambda: node.failsafe.active is Failsafe.PUBLISHERS
                            and node.inputs.dropped > 0), timeout=60.0)
        assert ros.spin(fly(lambda: commands[-1] == node.params['failsafe.command']))
    finally:
        relay.send_signal(signal.SIGINT)
        relay.wait(timeout=30)
    assert ros.spin(fly(lambda: node.failsafe.active is None), timeout=30.0)  # the relay has gone
    assert node.inputs.restarts == 0
    rate = node.params['limits.input_rate_max']
    assert max(abs(b - a) for a, b in zip(commands, commands[1:])) <= rate + 1e-12

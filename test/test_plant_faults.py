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

"""Fault injection on the plant simulator: bad commands, a diverging plant."""

import math

from auv_mpc_ros.core.plant_base import PlantDivergedError
from auv_mpc_ros.core.vehicle_file import load_vehicle
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import Log
from rclpy.parameter import Parameter
from std_msgs.msg import Float64
from topic_probe import RecordingProbe, values


def test_plant_saturates_and_ignores_bad_commands_and_reports_them(ros):
    probe = RecordingProbe(ros)
    node = ros.add(PlantSimulator(namespace=ros.ns, context=ros.context, parameter_overrides=[
        Parameter('plant', value='linear'), Parameter('diagnostics_period', value=0.05)]))
    limits = load_vehicle(node.params['vehicle']).limits
    thrust_max, fin_max = limits.thrust_max, limits.fin_max
    for axis, value in (('speed', 20.0), ('steering', -0.5), ('depth', math.inf),
                        ('depth', math.nan)):
        count = node.rejected_commands + node.saturated_commands
        probe.command_publishers[axis].publish(Float64(data=value))
        assert ros.spin(lambda: node.rejected_commands + node.saturated_commands == count + 1)
    assert (node.saturated_commands, node.rejected_commands) == (2, 2)
    assert node.commands.stern_plane == 0.0  # the non-finite commands: the actuator holds
    assert ros.spin(lambda: node.plant.state.thrust == thrust_max
                    and node.plant.state.rudder == -fin_max)  # saturated by the actuator
    name = node.get_fully_qualified_name()
    assert ros.spin(lambda: any(s.name == name and s.level == DiagnosticStatus.WARN
                                for s in probe.statuses))
    warned = [s for s in probe.statuses if s.name == name and s.level == DiagnosticStatus.WARN]
    text = ' '.join(s.message for s in warned)
    assert 'out-of-range commands saturated' in text and 'non-finite commands ignored' in text
    assert values(warned[-1])['saturated_commands'] == '2'
    assert values(warned[-1])['rejected_commands'] == '2'
    assert probe.logged(node, Log.WARN, 'cmd/thrust command 20.0 outside [0.0, 11.0]')
    assert probe.logged(node, Log.WARN, 'ignored non-finite cmd/stern_plane command inf')
    count = len(probe.statuses)  # no new bad commands: back to OK
    assert ros.spin(lambda: any(s.name == name and s.level == DiagnosticStatus.OK
                                for s in probe.statuses[count:]))


def test_a_stopped_plant_reports_error(ros):
    probe = RecordingProbe(ros)
    node = ros.add(PlantSimulator(namespace=ros.ns, context=ros.context, parameter_overrides=[
        Parameter('plant', value='linear')]))

    def diverge(commands, duration):
        raise PlantDivergedError('injected divergence')

    node.plant.step = diverge
    assert ros.spin(lambda: node.stopped)
    name = node.get_fully_qualified_name()
    assert ros.spin(lambda: any(s.name == name and s.level == DiagnosticStatus.ERROR
                                and 'injected divergence' in s.message for s in probe.statuses))
    assert probe.logged(node, Log.ERROR, 'plant stopped at t = 0.000 s: injected divergence')

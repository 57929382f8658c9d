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
Identification over the ROS topics: the four nodes as processes, started as ``ros2 run`` does.

The plant's command inputs are remapped to ``cmd_dithered/*`` and
``auv_mpc_identify --ros`` sits between the controllers and the plant.
"""

import itertools
import math
import os
import subprocess
import sys

from auv_mpc_ros import identify_cli
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.identification_experiment import Excitation, experiment_phases
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.remus100 import linearise
from auv_mpc_ros.core.vehicle import VehicleState
from auv_mpc_ros.launcher.processes import CHILD_COMMANDS, stop_children
from auv_mpc_ros.nodes import conversions, qos
from auv_mpc_ros.nodes.identification_node import DITHERED_TOPICS, IdentificationExperiment
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy.node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
import yaml

_namespaces = itertools.count()
PARAMS = """
/**/plant_simulator:
  ros__parameters:
    initial: {depth: 30.0, speed: 1.54}
    lockstep_subscribers: 4   # the three controllers and the experiment
/**/steering_controller:
  ros__parameters:
    mpc: {hold: {input_rate_weight: 0.0}}   # one design throughout, as docs/identification.md
/**/depth_controller:
  ros__parameters:
    mpc: {hold: {input_rate_weight: 0.0}}
/**:
  ros__parameters:
    lockstep: true
"""


@pytest.fixture(params=[True])
def vehicle(tmp_path, request):
    """Start plant_simulator (commands remapped to cmd_dithered/*) and the three controllers."""
    remapped = request.param
    namespace = f'/test_identify_ros_{os.getpid()}_{next(_namespaces)}'
    params = tmp_path / 'params.yaml'
    params.write_text(PARAMS)
    remaps = [argument for axis, topic in DITHERED_TOPICS.items()
              for argument in ('-r', f'{qos.COMMAND_TOPICS[axis]}:={topic}')]
    children = []
    try:
        for name, module in CHILD_COMMANDS.items():
            command = [sys.executable, '-m', *module, '--ros-args', '-r', f'__ns:={namespace}',
                       '--params-file', str(params)] + (
                           remaps if name == PLANT_NODE and remapped else [])
            children.append(subprocess.Popen(command, stdout=subprocess.DEVNULL,
                                             stderr=subprocess.PIPE, text=True,
                                             start_new_session=True))
        yield namespace
    finally:
        stop_children(children)
        for child in children:
            _, err = child.communicate(timeout=30)
            assert 'Traceback' not in err, err


def test_identification_over_the_topics_of_four_processes(vehicle, tmp_path, capsys):
    out = tmp_path / 'identified'
    code = identify_cli.main(['--ros', '--namespace', vehicle, '--lockstep', '--axes', 'depth',
                              '--speeds', '1.54', '--duration', '60', '--settle', '10',
                              '--stall-timeout', '60', '--out', str(out)])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert 'depth at 1.54 m/s' in captured.out
    models = yaml.safe_load((out / 'identified_models.yaml').read_text())
    assert models['data'] == f'closed-loop experiment over the ROS topics of {vehicle}'
    entry = models['axes']['depth']['models'][0]
    linear = linearise(make_plant(load_params()['plant_simulator']), 1.54)['depth']
    # 60 s of dithered flight through DDS: the fin gains and the large entries within 10 %.
    np.testing.assert_allclose(entry['B'], linear.B[:, 0], rtol=0.1)
    np.testing.assert_allclose(np.array(entry['A'])[:2, :2], linear.A[:2, :2], rtol=0.1)
    assert entry['held_out_fit_percent']['z'] >= 95.0
    params = load_params(out / 'identified_params.yaml')
    assert params['depth_controller']['model.source'] == 'identified'


@pytest.mark.parametrize('vehicle', [False], indirect=True)
def test_a_plant_not_taking_the_dithered_commands_is_refused(vehicle, tmp_path, capsys):
    out = tmp_path / 'never'
    code = identify_cli.main(['--ros', '--namespace', vehicle, '--lockstep', '--axes', 'depth',
                              '--duration', '60', '--settle', '2', '--stall-timeout', '60',
                              '--out', str(out)])
    error = capsys.readouterr().err
    assert code == 1
    assert 'the plant does not take its thrust command from cmd_dithered/thrust' in error
    assert error.count('\n') == 1, error
    assert not out.exists()


def test_no_running_vehicle_is_one_error_and_no_file(tmp_path, capsys):
    out = tmp_path / 'never'
    namespace = f'/test_identify_ros_{os.getpid()}_{next(_namespaces)}'
    code = identify_cli.main(['--ros', '--namespace', namespace, '--axes', 'depth',
                              '--duration', '60', '--stall-timeout', '2', '--out', str(out)])
    error = capsys.readouterr().err
    assert code == 1
    assert error.startswith('auv_mpc_identify: error: no state on ') and \
        error.count('\n') == 1, error
    assert 'is plant_simulator running' in error
    assert not out.exists()


def test_leaving_the_envelope_stops_the_dither_and_ends_the_experiment(ros):
    phases = experiment_phases([1.54], ['depth'], Excitation(duration=10.0, settle=0.0), 0.2)
    node = ros.add(IdentificationExperiment(
        phases, {'depth': (-0.237, 0.237)}, 0.2, None, None, lockstep=True, namespace=ros.ns,
        context=ros.context))
    plant = ros.add(rclpy.node.Node('fake_plant', namespace=ros.ns, context=ros.context))
    odom = plant.create_publisher(Odometry, qos.ODOM_TOPIC, qos.STATE_QOS)
    actuators = plant.create_publisher(JointState, qos.ACTUATORS_TOPIC, qos.STATE_QOS)
    applied, depth_setpoints = [], []
    for axis, topic in DITHERED_TOPICS.items():
        plant.create_subscription(Float64, topic, lambda m, axis=axis: applied.append(
            (axis, m.data)), qos.COMMAND_QOS)
    plant.create_subscription(Float64, qos.SETPOINT_TOPICS['depth'],
                              lambda m: depth_setpoints.append(m.data), qos.SETPOINT_QOS)
    command = plant.create_publisher(Float64, qos.COMMAND_TOPICS['depth'], qos.COMMAND_QOS)

    def state(k, pitch):
        stamp = conversions.time_message(round(k * 0.2 * conversions.NANOSECONDS))
        vehicle = VehicleState(down=30.0, u=1.54, pitch=pitch)
        odom.publish(conversions.state_to_odometry(vehicle, stamp))
        actuators.publish(conversions.actuators_message(vehicle, stamp))

    assert ros.spin(lambda: all(node.count_subscribers(f'{ros.ns}/{topic}') == 1
                                for topic in DITHERED_TOPICS.values()), 30.0)
    state(0, 0.0)
    assert ros.spin(lambda: depth_setpoints, 30.0)  # the experiment started
    # Around the depth the vehicle is at, moved by the set-point PRBS.
    assert depth_setpoints[0] == pytest.approx(30.0 + phases[0].moves[0])
    assert phases[0].moves[0] != 0.0
    command.publish(Float64(data=0.01))
    assert ros.spin(lambda: applied, 30.0)
    assert applied[-1] == ('depth', pytest.approx(0.01 + phases[0].dither[0]))
    assert phases[0].dither[0] != 0.0
    state(1, math.radians(25.0))  # beyond the 20 deg of the envelope
    assert ros.spin(lambda: node.finished, 30.0)
    assert 'experiment aborted (depth at 1.54 m/s' in node.error and 'pitch 25.0' in node.error
    assert ros.spin(lambda: depth_setpoints[-1] == 30.0, 30.0)  # back to the operating point
    command.publish(Float64(data=0.02))
    assert ros.spin(lambda: len(applied) == 2, 30.0)
    assert applied[-1] == ('depth', 0.02)  # passed through, undithered
    assert not node.segments

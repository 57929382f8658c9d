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
import os
import subprocess
import sys

from auv_mpc_ros import identify_cli
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.plants import make_plant
from auv_mpc_ros.core.remus100 import linearise
from auv_mpc_ros.launcher.processes import CHILD_COMMANDS, stop_children
from auv_mpc_ros.nodes.identification_node import DITHERED_TOPICS
from auv_mpc_ros.nodes.params import PLANT_NODE
from auv_mpc_ros.nodes.qos import COMMAND_TOPICS
import numpy as np
import pytest
import yaml

_namespaces = itertools.count()
PARAMS = """
/**/plant_simulator:
  ros__parameters:
    initial: {depth: 30.0, speed: 1.54}
    lockstep_subscribers: 4   # the three controllers and the experiment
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
              for argument in ('-r', f'{COMMAND_TOPICS[axis]}:={topic}')]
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

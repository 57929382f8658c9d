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

"""Node parameters: the shipped params file, descriptors, live tuning, bad params files."""

import itertools
import os
from pathlib import Path
import signal
import subprocess
import sys

from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import default_params_file, load_params, ROS_PARAMETERS
from auv_mpc_ros.core.guide import GUIDANCE_NODE
from auv_mpc_ros.nodes.controller_node import ControllerNode
from auv_mpc_ros.nodes.node_process import params_files
from auv_mpc_ros.nodes.param_schema import describe, load_schema, NODE_SECTIONS, node_specs, \
    PLANT_NODE, SCHEMA_FILE_NAME
from auv_mpc_ros.nodes.params import ParameterError
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
import pytest
from rclpy.parameter import Parameter
import yaml

_namespaces = itertools.count()


def namespace() -> str:
    return f'/test_params_{os.getpid()}_{next(_namespaces)}'


def make_node(context, name: str, **kwargs):
    if name == PLANT_NODE:
        return PlantSimulator(namespace=namespace(), context=context, **kwargs)
    return ControllerNode(name.split('_')[0], namespace=namespace(), context=context, **kwargs)


NODES = [PLANT_NODE] + [node_name(axis) for axis in AXES]


def test_table_covers_the_params_file():
    params = load_params()
    for node in NODES + [GUIDANCE_NODE]:
        specs = node_specs(node)
        assert set(specs) <= set(params[node]), node
        for name, value in params[node].items():
            spec = describe(node, name)
            assert spec is not None, (node, name)
            assert type(value) is spec.kind, (node, name, value)
            if spec.low is not None:
                assert spec.low <= value <= spec.high, (node, name, value)


def test_every_schema_entry_describes_a_shipped_parameter():
    # One home per parameter: no description of a parameter the params file does not have
    # (the families and the optional controller parameters may be absent).
    params = load_params()
    schema = load_schema(Path(default_params_file()).parent / SCHEMA_FILE_NAME)
    assert schema == load_schema()  # the installed schema is the source one
    for node, sections in NODE_SECTIONS.items():
        for section in sections:
            missing = set(schema[section]) - set(params[node])
            assert not missing, (node, section, missing)


@pytest.mark.parametrize('entry, message', [
    ({'type': 'double', 'description': 'x'}, 'needs a type'),
    ({'type': 'float'}, 'needs a type'),
    ({'type': 'float', 'description': 'x', 'unit': 'm'}, 'needs a type'),
    ({'type': 'str', 'range': [0, 1], 'description': 'x'}, 'range'),
    ({'type': 'float', 'range': [2.0, 1.0], 'description': 'x'}, 'range'),
])
def test_a_malformed_schema_entry_is_named(tmp_path, entry, message):
    schema = yaml.safe_load((Path(default_params_file()).parent / SCHEMA_FILE_NAME).read_text())
    schema['guidance']['lookahead'] = entry
    path = tmp_path / SCHEMA_FILE_NAME
    path.write_text(yaml.safe_dump(schema))
    with pytest.raises(ValueError, match=f"{SCHEMA_FILE_NAME}: schema entry 'lookahead'.*"
                                         f'{message}'):
        load_schema(path)


@pytest.mark.parametrize('name', NODES)
def test_shipped_params_file_loads(context, name):
    path = default_params_file()
    node = make_node(context, name, cli_args=['--ros-args', '--params-file', str(path)])
    try:
        expected = load_params()[name]
        for key, value in expected.items():
            assert node.get_parameter(key).value == value, key
        declared = {p for p in node._parameters if p not in ROS_PARAMETERS}
        assert declared == set(expected)  # the params file's parameters, no more
        descriptor = node.describe_parameter('limits.input_max' if name != PLANT_NODE
                                             else 'integration_step')
        assert descriptor.description
        assert descriptor.floating_point_range
    finally:
        node.destroy_node()


def test_params_file_values_reach_a_namespaced_node(context, tmp_path):
    # rcl matches keys against the full node name: /**/ reaches nodes in any namespace, and
    # the shared /** block reaches every node.
    path = tmp_path / 'params.yaml'
    path.write_text(yaml.safe_dump({
        '/**': {'ros__parameters': {'failsafe': {'stale_periods': 4.0}}},
        '/**/depth_controller': {'ros__parameters': {'mpc': {'output_weight': 2.5}}}}))
    node = make_node(context, 'depth_controller',
                     cli_args=['--ros-args', '--params-file', str(path)])
    try:
        assert node.get_namespace().count('/') == 1 and node.get_namespace() != '/'
        assert node.get_parameter('mpc.output_weight').value == 2.5
        assert node.controller.controller.settings.output_weight == 2.5
        assert node.params['failsafe.stale_periods'] == 4.0
    finally:
        node.destroy_node()


def test_params_files_are_read_from_the_ros_arguments():
    assert params_files(['prog', '--ros-args', '--params-file', 'a.yaml', '-p', 'x:=1',
                         '--params-file', 'b.yaml', '--', '--params-file', 'c.yaml']) == [
        'a.yaml', 'b.yaml']
    assert params_files(['prog', '--params-file', 'a.yaml']) == []


@pytest.mark.parametrize('name, value, reason', [
    ('mpc.output_weight', -1.0, 'range'),          # below the descriptor range
    ('limits.input_max', 2.0, 'range'),            # above the fin range
    ('mpc.output_weight', 5, 'type'),              # int for a double: no coercion
    ('control_period', 0.1, 'read-only'),          # needs a restart
    ('limits.input_min', 0.3, 'input'),            # cross-field: min above max
])
def test_set_parameters_rejects(context, name, value, reason):
    node = make_node(context, 'steering_controller')
    try:
        before = node.get_parameter(name).value
        controller = node.controller
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful
        assert result.reason
        assert node.get_parameter(name).value == before
        assert node.controller is controller
    finally:
        node.destroy_node()


def test_setpoint_bounds_cross_check(context):
    node = make_node(context, 'depth_controller')
    try:
        result = node.set_parameters([Parameter('setpoint.min', value=150.0)])[0]
        assert not result.successful and 'setpoint.min' in result.reason
    finally:
        node.destroy_node()


def test_live_tuning_rebuilds_the_controller_bumplessly(context):
    node = make_node(context, 'depth_controller')
    try:
        node.controller.controller.reset(0.05)
        old = node.controller
        result = node.set_parameters([Parameter('mpc.input_rate_weight', value=3.0),
                                      Parameter('setpoint.max', value=50.0)])
        assert all(r.successful for r in result)
        assert node.controller is not old
        assert node.controller.controller.settings.input_rate_weight == 3.0
        assert node.controller.setpoint_range == (0.0, 50.0)
        assert node.controller.controller.previous_input == 0.05
        assert node.params['mpc.input_rate_weight'] == 3.0
    finally:
        node.destroy_node()


def test_bad_override_raises_parameter_error_naming_it(context):
    with pytest.raises(ParameterError, match='limits.input_rate_max'):
        make_node(context, 'speed_controller',
                  parameter_overrides=[Parameter('limits.input_rate_max', value=-1.0)])
    with pytest.raises(ParameterError, match='plant'):
        make_node(context, PLANT_NODE, parameter_overrides=[Parameter('plant', value='boat')])


@pytest.mark.parametrize('module, section, parameters, named', [
    (['auv_mpc_ros.nodes.controller_node', 'depth'], 'depth_controller',
     {'limits': {'input_max': 5.0}}, 'limits.input_max'),
    (['auv_mpc_ros.nodes.controller_node', 'speed'], 'speed_controller',
     {'mpc': {'laguerre_terms': 5.0}}, 'mpc.laguerre_terms'),
    (['auv_mpc_ros.nodes.plant_simulator'], PLANT_NODE, {'plant': 'boat'}, 'plant'),
])
def test_invalid_params_file_exits_with_one_line(tmp_path, module, section, parameters,
                                                 named):
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({f'/**/{section}': {'ros__parameters': parameters}}))
    process = subprocess.run(
        [sys.executable, '-m', *module, '--ros-args', '--params-file', str(path),
         '-r', f'__ns:={namespace()}'],
        capture_output=True, text=True, timeout=30)
    assert process.returncode == 1
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1, process.stderr
    assert named in lines[0] and 'Traceback' not in process.stderr


def test_a_command_line_p_beats_the_shipped_node_sections(context):
    # rcl puts -p into the /** section; the shipped file keeps /** last so that it wins.
    path = default_params_file()
    node = make_node(context, 'depth_controller', cli_args=[
        '--ros-args', '--params-file', str(path), '-p', 'mpc.input_rate_weight:=0.02'])
    try:
        assert node.get_parameter('mpc.input_rate_weight').value == 0.02
        assert node.controller.controller.settings.input_rate_weight == 0.02
    finally:
        node.destroy_node()


@pytest.mark.parametrize('module', [['auv_mpc_ros.nodes.controller_node', 'depth'],
                                    ['auv_mpc_ros.nodes.plant_simulator']])
@pytest.mark.parametrize('text, ros_args, named', [
    ('- a\n- b\n', [], 'expected a map'),                       # a list, not a map
    ('a: [\n', [], 'not valid YAML'),                           # broken YAML
    (None, [], 'No such file'),                                  # missing file
    ('/**:\n  ros__parameters: {}\n', ['-r', '__ns:=bad ns!'], "invalid namespace 'bad ns!'"),
])
def test_bad_ros_arguments_exit_1_with_one_line(tmp_path, module, text, ros_args, named):
    path = tmp_path / 'params.yaml'
    if text is not None:
        path.write_text(text)
    process = subprocess.run(
        [sys.executable, '-m', *module, '--ros-args', '--params-file', str(path),
         *(ros_args or ['-r', f'__ns:={namespace()}'])],
        capture_output=True, text=True, timeout=60)
    lines = process.stderr.strip().splitlines()
    assert process.returncode == 1 and len(lines) == 1, process.stderr
    assert named in lines[0] and 'Traceback' not in process.stderr


@pytest.mark.parametrize('name, node_name_, value', [
    ('limits.input_max', 'steering_controller', 0.3),    # above the 0.237 rad fins
    ('failsafe.command', 'depth_controller', -0.5),      # beyond the fins too
    ('limits.input_max', 'speed_controller', 20.0),      # above the 11 N propeller
    ('setpoint.max', 'depth_controller', 500.0),         # below the 100 m rating
])
def test_ranges_come_from_the_vehicle_envelope(context, name, node_name_, value):
    node = make_node(context, node_name_)
    try:
        descriptor = node.describe_parameter(name)
        low, high = (descriptor.floating_point_range[0].from_value,
                     descriptor.floating_point_range[0].to_value)
        assert not low <= value <= high
        assert (low, high) in ((-0.237, 0.237), (0.0, 11.0), (0.0, 100.0))
        assert not node.set_parameters([Parameter(name, value=value)])[0].successful
    finally:
        node.destroy_node()


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_node_is_built_ends_it_at_once(signum):
    # ros2 launch's Ctrl-C while the controllers build their MPC designs (seconds at load
    # 11): the node must stop then, not once built (launch escalated to SIGTERM after 5 s),
    # and as cleanly as a node stopped while it spins (exit 0: launch says "finished
    # cleanly", not "process has died").
    # The build is Python work, as the MPC designs are: a signal that the kernel hands to
    # another thread of the process (rclpy's, DDS's) is run by the main thread at its next
    # bytecode, which one long sleep would postpone for its whole length.
    script = ('import os, signal, sys, time\n'
              'from auv_mpc_ros.nodes.node_process import run_node\n'
              'def slow_node():\n'
              f'    os.kill(os.getpid(), {int(signum)})\n'
              '    deadline = time.monotonic() + 50.0\n'
              '    while time.monotonic() < deadline:\n'
              '        time.sleep(0.01)\n'
              '    sys.exit("the build went on after the signal")\n'
              'sys.exit(run_node(slow_node, "slow_node"))\n')
    process = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                             timeout=60)
    assert process.returncode == 0, process.stderr
    assert 'Traceback' not in process.stderr, process.stderr

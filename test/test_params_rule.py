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
One rule for params files, rcl's: core.config resolves sections exactly as a real node does.

Each case writes params files, starts a plain rclpy node that declares every
override it is given, and compares its values with
:func:`auv_mpc_ros.core.config.resolve` for the same full node name.
"""

from auv_mpc_ros.core.config import key_matches, merged_sections, read_params_file, resolve, \
    unknown_parameters
import pytest
import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node

TRICKY = """
/**/n:
  ros__parameters: {a: specific_first, k: 1}
/**:
  ros__parameters: {a: shared, b: shared}
n:
  ros__parameters: {c: bare}
/ns/n:
  ros__parameters: {d: full, nested: {x: 2.5}}
/*/n:
  ros__parameters: {e: one_token}
/ns/*:
  ros__parameters: {f: any_name, a: ns_star}
/ns:
  n:
    ros__parameters: {g: namespace_map}
/**/deep/**/n:
  ros__parameters: {h: deep}
"""
SECOND = """
/**/n:
  ros__parameters: {a: second_file, b: second_file}
/ns/n:
  ros__parameters: {d: second_full}
/other:
  ros__parameters: {z: 0}
"""


def node_values(files, namespace, extra=()):
    context = rclpy.context.Context()
    rclpy.init(context=context)
    try:
        node = Node('n', namespace=namespace, context=context, cli_args=[
            '--ros-args', *[a for f in files for a in ('--params-file', str(f))], *extra],
            automatically_declare_parameters_from_overrides=True,
            start_parameter_services=False)
        try:
            return {name: node.get_parameter(name).value for name in node._parameters
                    if name not in ('use_sim_time', 'start_type_description_service')}
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


@pytest.fixture
def files(tmp_path):
    tricky, second = tmp_path / 'tricky.yaml', tmp_path / 'second.yaml'
    tricky.write_text(TRICKY)
    second.write_text(SECOND)
    return tricky, second


@pytest.mark.parametrize('namespace', ['/', '/ns', '/x', '/deep', '/a/deep/b', '/ns/deep'])
@pytest.mark.parametrize('which', [(0,), (0, 1), (1, 0)])
def test_sections_reach_a_node_as_rcl_applies_them(files, namespace, which):
    chosen = [files[i] for i in which]
    sections = [section for path in chosen for section in read_params_file(path)]
    full = f'{namespace.rstrip("/")}/n'
    assert node_values(chosen, namespace) == resolve(sections, full), (full, which)


def test_a_command_line_p_joins_the_shared_section(files):
    tricky, _ = files
    sections = read_params_file(tricky) + [('/**', {'a': 'cli', 'k': 7})]
    got = node_values([tricky], '/ns', ['-p', 'a:=cli', '-p', 'k:=7'])
    assert got == resolve(sections, '/ns/n')
    assert got['k'] == 7  # /** comes after /**/n in the file: -p wins there ...
    assert got['a'] == 'ns_star'  # ... but not over the later /ns/* section


@pytest.mark.parametrize('key, node, reached', [
    ('/**', '/n', True), ('/**/n', '/n', True), ('/**/n', '/a/b/n', True),
    ('n', '/n', True), ('n', '/a/n', False), ('/*/n', '/n', False), ('/*/n', '/a/n', True),
    ('/a/*', '/a/n', True), ('/a/*', '/a/b/n', False),
])
def test_key_patterns(key, node, reached):
    assert key_matches(key, node) is reached


def test_namespaced_maps_and_nested_parameters_are_read(files):
    sections = read_params_file(files[0])
    assert ('/ns/n', {'d': 'full', 'nested.x': 2.5}) in sections
    assert ('/ns/n', {'g': 'namespace_map'}) in sections
    assert ('/n', {'c': 'bare'}) in sections
    assert dict(merged_sections(sections))['/ns/n'] == {
        'd': 'full', 'nested.x': 2.5, 'g': 'namespace_map'}


def test_a_wildcard_inside_a_name_is_refused_by_both(tmp_path):
    path = tmp_path / 'partial.yaml'
    path.write_text('/ns/n*:\n  ros__parameters: {a: 1}\n')
    with pytest.raises(ValueError, match='n\\*'):
        read_params_file(path)
    with pytest.raises(_rclpy.RCLInvalidROSArgsError):
        node_values([path], '/ns')


def test_misspelt_keys_and_node_names_are_named_with_the_nearest_known_one():
    known = {'depth_controller': {'mpc.input_rate_weight': 1.0, 'setpoint.max': 100.0}}
    messages = unknown_parameters([
        ('/**/depth_controller', {'mpc.input_rate_wieght': 2.0, 'setpoint.max': 50.0,
                                  'use_sim_time': True}),
        ('/**/depth_controler', {'setpoint.max': 50.0}),
        ('/other_ns/depth_controller', {'anything': 1}),  # another namespace: not ours
    ], known)
    assert len(messages) == 2, messages
    assert "'mpc.input_rate_wieght'" in messages[0]
    assert "did you mean 'mpc.input_rate_weight'" in messages[0]
    assert "'/**/depth_controler'" in messages[1]
    assert "did you mean 'depth_controller'" in messages[1]

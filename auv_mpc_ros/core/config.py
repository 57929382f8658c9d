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
Read the ROS 2 params file ``config/auv_mpc.yaml`` without ROS.

The same file feeds the ROS nodes (``--ros-args --params-file``), the headless
simulator and the design report, so every number has one home.  Nested YAML
maps become dotted names, as ROS 2 does (``limits.input_max``).
"""

import os
from pathlib import Path
import sys
from typing import Any, Dict, Optional

import yaml

PACKAGE = 'auv_mpc_ros'
PARAMS_FILE_NAME = 'auv_mpc.yaml'

#: libyaml's C parser where PyYAML has it: 10-20x faster than the Python one (start-up).
_YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)


def read_yaml(stream) -> Any:
    """Parse a YAML document safely (plain data only); yaml.YAMLError when malformed."""
    return yaml.load(stream, Loader=_YAML_LOADER)  # noqa: S506 - a safe loader


def default_params_file() -> Path:
    """
    Locate ``auv_mpc.yaml``: the source checkout this module runs from, else an install.

    A source tree is preferred so that edits to ``config/`` take effect without a
    reinstall; installs are searched in ``share/auv_mpc_ros/config`` under every
    prefix of ``AMENT_PREFIX_PATH``, then under ``sys.prefix``.
    """
    source_tree = Path(__file__).resolve().parents[2]
    candidates = []
    if (source_tree / 'package.xml').is_file():
        candidates.append(source_tree / 'config' / PARAMS_FILE_NAME)
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    candidates += [Path(prefix) / 'share' / PACKAGE / 'config' / PARAMS_FILE_NAME
                   for prefix in prefixes + [sys.prefix]]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(
        f'{PARAMS_FILE_NAME} not found; looked in: ' + ', '.join(str(c) for c in candidates))


def flatten(tree: Dict[str, Any], prefix: str = '') -> Dict[str, Any]:
    """Flatten nested maps into ROS 2 dotted parameter names."""
    flat = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, dict):
            flat.update(flatten(value, name + '.'))
        else:
            flat[name] = value
    return flat


def load_params(path: Optional[os.PathLike] = None) -> Dict[str, Dict[str, Any]]:
    """
    Read a ROS 2 params file into ``{node_name: {dotted_name: value}}``.

    Node sections may be written as ROS 2 matches them: ``/**/depth_controller``
    (any namespace), ``/auv/depth_controller`` or ``depth_controller``; each is
    keyed by the bare node name.  Parameters under the wildcard ``/**`` are merged
    into every node (node values win).  Raises ValueError naming the file when it
    is not a params file or names a node twice.
    """
    path = Path(path) if path is not None else default_params_file()
    with open(path) as stream:
        try:
            document = read_yaml(stream)
        except yaml.YAMLError as error:
            raise ValueError(f'{path}: not valid YAML: {error}') from None
    if not isinstance(document, dict):
        raise ValueError(f'{path}: expected a map of node names to ros__parameters')
    nodes = {}
    for node, section in document.items():
        if not isinstance(section, dict) or not isinstance(section.get('ros__parameters'), dict):
            raise ValueError(f'{path}: node {node!r} has no ros__parameters map')
        name = str(node).strip('/')
        name = name if name == '**' else name.rsplit('/', 1)[-1]
        if name in nodes:
            raise ValueError(f'{path}: node {name!r} has more than one section')
        nodes[name] = flatten(section['ros__parameters'])
    shared = nodes.pop('**', {})
    return {node: {**shared, **params} for node, params in nodes.items()}


def node_params(node: str, path: Optional[os.PathLike] = None) -> Dict[str, Any]:
    """Parameters of one node from the params file; KeyError naming the node if absent."""
    params = load_params(path)
    if node not in params:
        raise KeyError(f'no parameters for node {node!r} (have {sorted(params)})')
    return params[node]

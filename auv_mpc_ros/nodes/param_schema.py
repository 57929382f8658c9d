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
What each node parameter means: type, range, read-only flag, description with its unit.

One home each: the meaning in ``config/parameters.yaml`` (the schema, read
here), the value in ``config/auv_mpc.yaml``.  Both are found in the package's
share directory through the ament index (:func:`installed_config_file`).
"""

from dataclasses import dataclass
import functools
from pathlib import Path
import sys
from typing import Any, Dict, Mapping, Optional

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from auv_mpc_ros.core.autopilot import node_name
from auv_mpc_ros.core.config import default_params_file, PACKAGE, read_yaml
from auv_mpc_ros.core.guide import GUIDANCE_NODE
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.parameter import Parameter
import yaml

PLANT_NODE = 'plant_simulator'
SCHEMA_FILE_NAME = 'parameters.yaml'
#: Value types of the schema's ``type`` field.
KINDS = {'float': float, 'int': int, 'str': str, 'bool': bool, 'list': list}
#: Sections of the schema that describe each node, in declaration order.
NODE_SECTIONS = {
    PLANT_NODE: ('shared', 'plant_simulator'),
    node_name('speed'): ('shared', 'controller', 'speed_controller'),
    node_name('steering'): ('shared', 'controller', 'fin_controller', 'steering_controller'),
    node_name('depth'): ('shared', 'controller', 'fin_controller', 'depth_controller'),
    GUIDANCE_NODE: ('shared', 'guidance'),
}
#: Controller parameters a params file may leave out, and families (every name starting
#: with a key of the section).
OPTIONAL_SECTION, FAMILY_SECTION = 'controller_optional', 'controller_families'
_ENTRY_KEYS = {'type', 'range', 'read_only', 'description'}


@dataclass(frozen=True)
class ParamSpec:
    """
    What a parameter means and which values it may take.

    :param kind: Python type of the value (float, int, str, bool or list of str).
    :param description: meaning and unit, shown by ``ros2 param describe``.
    :param low: lowest accepted value (numbers only; None = unbounded).
    :param high: highest accepted value (numbers only).
    :param read_only: True when a change needs a restart of the node.
    """

    kind: type
    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    read_only: bool = False

    @classmethod
    def from_entry(cls, name: str, entry: Mapping[str, Any]) -> 'ParamSpec':
        """Build the spec of ``name`` from its schema entry; ValueError naming what is wrong."""
        if not isinstance(entry, Mapping) or set(entry) - _ENTRY_KEYS \
                or entry.get('type') not in KINDS or not entry.get('description'):
            raise ValueError(f'schema entry {name!r}: {entry!r} needs a type (one of '
                             f'{sorted(KINDS)}) and a description, and may have a range and '
                             'read_only')
        kind, bounds = KINDS[entry['type']], entry.get('range')
        if bounds is not None and not (kind in (float, int) and isinstance(bounds, list)
                                       and len(bounds) == 2 and bounds[0] <= bounds[1]):
            raise ValueError(f'schema entry {name!r}: range {bounds!r} must be [low, high] '
                             'of a float or int parameter')
        low, high = (None, None) if bounds is None else (kind(bounds[0]), kind(bounds[1]))
        return cls(kind, str(entry['description']), low, high, bool(entry.get('read_only')))

    def descriptor(self, name: str, default: Any) -> ParameterDescriptor:
        """Return the rclpy descriptor of parameter ``name`` whose default is ``default``."""
        descriptor = ParameterDescriptor(
            name=name, type=Parameter.Type.from_parameter_value(default).value,
            description=self.description, read_only=self.read_only)
        if self.kind is float and self.low is not None:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(self.low), to_value=float(self.high),
                                   step=0.0)]
        elif self.kind is int and self.low is not None:
            descriptor.integer_range = [
                IntegerRange(from_value=int(self.low), to_value=int(self.high), step=1)]
        return descriptor


def installed_config_file(name: str) -> Path:
    """
    Return the package's own ``config/<name>``, found through the ament index.

    ``get_package_share_directory`` over ``AMENT_PREFIX_PATH`` (a colcon or apt
    install, or a pip install with the variable set); without the variable, the
    ament index that a pip install writes under ``sys.prefix``; in a source
    checkout that is not installed, its own ``config/``.
    """
    try:
        share = Path(get_package_share_directory(PACKAGE))
    except (PackageNotFoundError, EnvironmentError):
        marker = Path(sys.prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages'
        if not (marker / PACKAGE).is_file():
            return default_params_file().parent / name
        share = Path(sys.prefix) / 'share' / PACKAGE
    return share / 'config' / name


@functools.lru_cache(maxsize=None)
def load_schema(path: Optional[Path] = None) -> Dict[str, Dict[str, ParamSpec]]:
    """
    Read the schema file (default: the installed one) into specs by section and name.

    ValueError naming the file and the entry when a section or an entry is malformed;
    OSError when the file cannot be read.
    """
    path = path or installed_config_file(SCHEMA_FILE_NAME)
    try:
        with open(path, encoding='utf-8') as stream:
            document = read_yaml(stream)
    except yaml.YAMLError as error:
        raise ValueError(f'{path}: not YAML: {" ".join(str(error).split())}') from None
    known = {section for sections in NODE_SECTIONS.values() for section in sections}
    known |= {OPTIONAL_SECTION, FAMILY_SECTION}
    if not isinstance(document, dict) or set(document) != known:
        raise ValueError(f'{path}: expected the sections {sorted(known)}')
    try:
        return {section: {name: ParamSpec.from_entry(name, entry)
                          for name, entry in (entries or {}).items()}
                for section, entries in document.items()}
    except ValueError as error:
        raise ValueError(f'{path}: {error}') from None


def node_specs(node: str) -> Dict[str, ParamSpec]:
    """Return the parameters ``node`` always declares (plant_simulator, <axis>_controller, ...)."""
    if node not in NODE_SECTIONS:
        raise ValueError(f'no parameter table for node {node!r}')
    schema = load_schema()
    return {name: spec for section in NODE_SECTIONS[node]
            for name, spec in schema[section].items()}


def describe(node: str, name: str) -> Optional[ParamSpec]:
    """Return the spec of parameter ``name`` of ``node``, or None if the schema lacks it."""
    spec = node_specs(node).get(name)
    if spec is None and node.endswith('_controller'):
        schema = load_schema()
        spec = schema[OPTIONAL_SECTION].get(name) or next(
            (family for prefix, family in schema[FAMILY_SECTION].items()
             if name.startswith(prefix)), None)
    return spec

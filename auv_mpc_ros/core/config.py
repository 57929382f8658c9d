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
Read ROS 2 params files without ROS, applying their sections as rcl does.

The same files feed the ROS nodes (``--ros-args --params-file``), the headless
simulator and the design report, so every number has one home.  Nested YAML
maps become dotted names, as ROS 2 does (``limits.input_max``).

Which sections reach a node follows rcl (checked against a real node by
``test/test_params_rule.py``): a section key is a node-name pattern, made
absolute if it is not (``depth_controller`` is ``/depth_controller``, so only a
node in the root namespace); ``*`` stands for one name token, ``**`` for any
number of tokens (``/**/depth_controller`` reaches that node in any namespace,
``/**`` every node).  Sections are applied in the order their key first
appears (across all files, in order); a later section wins, and a key seen
again later (the same key in a second file) merges into its first position.
``-p name:=value`` on the command line joins the ``/**`` section, so it beats
only the sections that come before the first ``/**``.

A params file given by the user is applied over the installed defaults
(:func:`default_params_file`), as the nodes apply it over the defaults they
declare; keys the defaults do not know are ignored with a warning that names
the nearest known key.
"""

import csv
import difflib
import logging
import math
import os
from pathlib import Path
import re
import sys
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import yaml

PACKAGE = 'auv_mpc_ros'
PARAMS_FILE_NAME = 'auv_mpc.yaml'
#: Namespace of the nodes unless told otherwise.
DEFAULT_NAMESPACE = '/auv'
#: Parameters every rclpy node declares itself (never unknown in a params file).
ROS_PARAMETERS = frozenset({'use_sim_time', 'start_type_description_service'})

#: One section of a params file: (node-name pattern, flat parameters).
Section = Tuple[str, Dict[str, Any]]

_logger = logging.getLogger(__name__)
_warned = set()
#: A token of a node-name key: a name, ``*`` (one token) or ``**`` (any number).
_TOKEN = re.compile(r'[A-Za-z0-9_]+|\*\*?')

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
    prefix of ``AMENT_PREFIX_PATH``, then under ``sys.prefix`` (a pip install).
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


def read_params_file(path: os.PathLike) -> List[Section]:
    """
    Return the sections of a ROS 2 params file in file order, keys made absolute.

    A map without ``ros__parameters`` is a namespace whose entries are nodes
    (``/ns: {node: {ros__parameters: ...}}`` is ``/ns/node``).  Raises OSError
    when the file cannot be read and ValueError naming the file when it is not
    a params file.
    """
    with open(path) as stream:
        try:
            document = read_yaml(stream)
        except yaml.YAMLError as error:
            raise ValueError(f'{path}: not valid YAML: {error}') from None
    if not isinstance(document, dict) or not document:
        raise ValueError(f'{path}: expected a map of node names to ros__parameters, got '
                         f'{type(document).__name__}')
    sections: List[Section] = []

    def walk(tree: Dict, prefix: str) -> None:
        for key, value in tree.items():
            name = f'{prefix}/{str(key).strip("/")}'
            bad = [token for token in name.split('/')[1:] if not _TOKEN.fullmatch(token)]
            if bad:
                raise ValueError(f'{path}: node name {key!r}: {bad[0]!r} is neither a name '
                                 '(letters, digits, _) nor a wildcard (* or **)')
            if not isinstance(value, dict) or not value:
                raise ValueError(f'{path}: node {key!r} has no ros__parameters map')
            if 'ros__parameters' not in value:
                walk(value, name)
                continue
            if not isinstance(value['ros__parameters'], dict):
                raise ValueError(f'{path}: ros__parameters of {key!r} is not a map')
            sections.append((name, flatten(value['ros__parameters'])))

    walk(document, '')
    return sections


def _pattern(key: str) -> 're.Pattern':
    parts = [{'**': r'(?:/[^/]+)*', '*': '/[^/]+'}.get(token, '/' + token)
             for token in key.strip('/').split('/')]
    return re.compile(''.join(parts) + '$')


def key_matches(key: str, node: str) -> bool:
    """Check that params-file key ``key`` reaches the node of full name ``node`` (rcl rule)."""
    return _pattern(key).match(node) is not None


def merged_sections(sections: Iterable[Section]) -> List[Section]:
    """Merge sections with the same key into the first one's place (later values win)."""
    merged: Dict[str, Dict[str, Any]] = {}
    for key, params in sections:
        merged.setdefault(key, {}).update(params)
    return list(merged.items())


def resolve(sections: Iterable[Section], node: str) -> Dict[str, Any]:
    """
    Return the parameters that ``sections`` give the node of full name ``node``.

    :param sections: :func:`read_params_file` output of each file, in order.
    :param node: full node name, e.g. ``/auv/depth_controller``.
    """
    values: Dict[str, Any] = {}
    for key, params in merged_sections(sections):
        if key_matches(key, node):
            values.update(params)
    return values


def full_name(node: str, namespace: str = DEFAULT_NAMESPACE) -> str:
    """Return the full name of ``node`` in ``namespace`` (``/auv/depth_controller``)."""
    namespace = namespace.strip('/')
    return f'/{namespace}/{node}' if namespace else f'/{node}'


def _node_names(sections: Iterable[Section]) -> List[str]:
    names = []
    for key, _ in sections:
        last = key.rsplit('/', 1)[-1]
        if '*' not in last and last not in names:
            names.append(last)
    return names


def unknown_parameters(sections: Sequence[Section], known: Dict[str, Dict[str, Any]],
                       namespace: str = DEFAULT_NAMESPACE, source: str = '',
                       node: Optional[str] = None) -> List[str]:
    """
    Describe each parameter of ``sections`` that no node it reaches knows.

    :param sections: sections of a user's params file.
    :param known: parameters per node name (the installed defaults).
    :param namespace: namespace of the nodes.
    :param source: the file, for the messages.
    :param node: check only the sections that reach this node (a node checking its own
        params files); otherwise a section that reaches no node is reported too.
    :return: one message per unknown key, naming the nearest known one.
    """
    where = f'{source}: ' if source else ''
    messages = []
    for key, params in sections:
        reached = [name for name in known if key_matches(key, full_name(name, namespace))]
        if node is not None and node not in reached:
            continue
        if not reached:
            # A known node in another namespace is not a mistake; a misspelt node name is.
            last = key.rsplit('/', 1)[-1]
            nearest = difflib.get_close_matches(last, sorted(known), n=1)
            if '*' not in last and last not in known:
                messages.append(f'{where}section {key!r} names no node of this package; '
                                'ignored' + (f' - did you mean {nearest[0]!r}?' if nearest
                                             else ''))
            continue
        names = set(ROS_PARAMETERS).union(*(known[name] for name in reached))
        for name in params:
            if name in names or name.startswith('qos_overrides.'):
                continue
            nearest = difflib.get_close_matches(name, sorted(names), n=1, cutoff=0.6)
            messages.append(f'{where}unknown parameter {name!r} in section {key!r} (reaches '
                            f'{", ".join(reached)}); ignored'
                            + (f' - did you mean {nearest[0]!r}?' if nearest else ''))
    return messages


def load_params(path: Optional[os.PathLike] = None,
                namespace: str = DEFAULT_NAMESPACE) -> Dict[str, Dict[str, Any]]:
    """
    Read the parameters of every node, ``{node_name: {dotted_name: value}}``, as ROS would.

    The installed defaults (:func:`default_params_file`), with ``path`` (a
    user's params file, possibly partial) applied over them by the rcl rule of
    the module docstring for nodes in ``namespace``.  Keys of ``path`` that the
    defaults lack are ignored and logged as warnings.  Raises OSError or
    ValueError naming the file.
    """
    defaults_file = default_params_file()
    default_sections = read_params_file(defaults_file)
    defaults = {node: resolve(default_sections, full_name(node, namespace))
                for node in _node_names(default_sections)}
    if path is None or Path(path).resolve() == defaults_file.resolve():
        return defaults
    sections = read_params_file(path)
    for message in unknown_parameters(sections, defaults, namespace, str(path)):
        if message not in _warned:  # once per process, however often the file is read
            _warned.add(message)
            _logger.warning(message)
    params = {}
    for node, values in defaults.items():
        given = resolve(sections, full_name(node, namespace))
        params[node] = {**values, **{name: value for name, value in given.items()
                                     if name in values}}
    return params


def read_number(value: Any, what: str, finite: bool = True) -> float:
    """
    Return a number read from a file as a float.

    ValueError naming ``what`` when ``value`` is not an int or float (a bool is
    not a number here), or, with ``finite``, is NaN or infinite.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'{what} must be a number, got {value!r}')
    if finite and not math.isfinite(value):
        raise ValueError(f'{what} must be finite, got {value}')
    return float(value)


def require_params(params: Mapping, names: Iterable[str]) -> None:
    """Raise ValueError naming every one of ``names`` missing from ``params``."""
    missing = [name for name in names if name not in params]
    if missing:
        raise ValueError(f'missing parameter(s): {", ".join(missing)}')


def check_keys(data: Any, allowed: set, what: str) -> None:
    """Raise ValueError naming ``what`` unless ``data`` is a map whose keys are all ``allowed``."""
    if not isinstance(data, Mapping):
        raise ValueError(f'{what} must be a map, got {data!r}')
    unknown = set(data) - allowed
    if unknown:
        raise ValueError(f'{what}: unknown keys {sorted(unknown)}; allowed {sorted(allowed)}')


def read_csv_rows(path: os.PathLike, header: str) -> List[Dict[str, float]]:
    """
    Read a CSV file of numbers into one ``{column: value}`` map per row.

    Lines starting with ``#`` are comments, and empty cells are left out of their
    row.  ValueError naming the file and row for an empty file (``header`` says
    which columns were expected), a row with too many cells or a cell that is not
    a number.
    """
    with open(path, newline='') as stream:
        reader = csv.DictReader(row for row in stream if not row.lstrip().startswith('#'))
        if reader.fieldnames is None:
            raise ValueError(f'{path}: empty CSV; expected a header {header}')
        rows = []
        for number, row in enumerate(reader, start=1):
            if None in row:
                raise ValueError(f'{path} row {number}: more cells than header columns')
            parsed = {}
            for key, cell in row.items():
                key = key.strip()
                cell = (cell or '').strip()
                if not cell:
                    continue
                try:
                    parsed[key] = float(cell)
                except ValueError:
                    raise ValueError(
                        f'{path} row {number}: {key} = {cell!r} is not a number') from None
            rows.append(parsed)
    return rows

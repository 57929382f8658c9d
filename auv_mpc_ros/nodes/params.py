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
Declaring the parameters of a node: defaults from the installed params file, checked live.

What each parameter means lives in :mod:`~auv_mpc_ros.nodes.param_schema`
(``config/parameters.yaml``), its value in ``config/auv_mpc.yaml``; here the
two meet on a node (:func:`declare_parameters`, :func:`watch_parameters`).
"""

from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Tuple

from auv_mpc_ros.core.config import load_params, PARAMS_FILE_NAME, read_params_file, \
    unknown_parameters
from auv_mpc_ros.core.plants import actuator_limits
from auv_mpc_ros.nodes.node_process import params_files
from auv_mpc_ros.nodes.param_schema import describe, installed_config_file, node_specs, \
    PLANT_NODE, SCHEMA_FILE_NAME
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node


def installed_params_file() -> Path:
    """Return the package's own ``config/auv_mpc.yaml`` (see :func:`installed_config_file`)."""
    return installed_config_file(PARAMS_FILE_NAME)


def envelope_ranges(params: Mapping[str, Mapping[str, Any]],
                    node: str) -> Dict[str, Tuple[float, float]]:
    """
    Return the accepted range of the parameters of ``node`` that the vehicle bounds.

    Input limits and failsafe commands stay within the actuators of the vehicle
    file (``plant_simulator.vehicle``: fins +/- ``fin_max``, thrust
    ``thrust_min`` .. ``thrust_max``); set-point bounds (and the depth limit)
    within the shipped ``setpoint.max``, the vehicle's rating.  These replace
    the table's wider ranges, so a params file or ``ros2 param set`` cannot ask
    a controller for a 0.5 rad rudder or a 500 m dive.

    :param params: the installed params (:func:`~auv_mpc_ros.core.config.load_params`).
    """
    if node == PLANT_NODE:
        return {}
    limits = actuator_limits(params[PLANT_NODE])
    axis = node[:-len('_controller')]
    inputs = (limits.thrust_min, limits.thrust_max) if axis == 'speed' \
        else (-limits.fin_max, limits.fin_max)
    ranges = {name: inputs for name in ('limits.input_min', 'limits.input_max',
                                        'failsafe.command')}
    rating = params[node].get('setpoint.max')
    if rating is not None:
        ranges.update({name: (0.0, float(rating)) for name in ('setpoint.min', 'setpoint.max')})
    if axis == 'depth':
        ranges['limits.depth_min'] = (0.0, float(rating))
    return ranges


class ParameterError(ValueError):
    """A parameter value that a node cannot start with; the message names the parameter."""


def declare_parameters(node: Node, table_name: str) -> Dict[str, Any]:
    """
    Declare every parameter of ``table_name`` on ``node`` and return the values.

    Defaults come from the installed params file (:func:`installed_params_file`,
    its ``/**`` block included); unknown keys in the ``--params-file`` arguments
    that reach this node are logged as warnings with the nearest known key;
    overrides (``--params-file``, ``-p``, ``parameter_overrides``) are checked
    by rclpy against the descriptors, whose ranges are narrowed to the vehicle
    (:func:`envelope_ranges`).  Raises :class:`ParameterError` naming the
    parameter when a value is out of range or of the wrong type, or when the
    params file and the schema do not agree on it.
    """
    installed = load_params(installed_params_file())
    defaults = installed[table_name]
    for path in params_files():
        for message in unknown_parameters(read_params_file(path), installed,
                                          node.get_namespace(), path, table_name):
            node.get_logger().warn(message)
    specs = node_specs(table_name)
    envelope = envelope_ranges(installed, table_name)
    values = {}
    for name in {**specs, **defaults}:
        if name not in defaults:
            raise ParameterError(f'parameter {name!r} of {table_name} has no default in the '
                                 'params file')
        spec = describe(table_name, name)
        if spec is None:
            raise ParameterError(f'parameter {name!r} of {table_name} is not described in '
                                 f'{SCHEMA_FILE_NAME}')
        if name in envelope:
            spec = replace(spec, low=envelope[name][0], high=envelope[name][1])
        try:
            values[name] = node.declare_parameter(
                name, defaults[name], spec.descriptor(name, defaults[name])).value
        except (InvalidParameterTypeException, InvalidParameterValueException) as error:
            raise ParameterError(f'parameter {name!r}: {error}') from None
    return values


def watch_parameters(node: Node, values: Dict[str, Any],
                     check: Callable[[Mapping[str, Any]], None],
                     apply: Callable[[Dict[str, Any]], None]) -> None:
    """
    Validate live parameter changes with ``check`` and hand accepted ones to ``apply``.

    ``check(candidate)`` gets the full parameter set with the changes merged
    in and raises ValueError to refuse them (the text becomes the reason shown
    by ``ros2 param set``); after a successful set, ``apply(values)`` gets the
    updated set.  ``values`` is updated in place.  Parameters not in ``values``
    (``use_sim_time`` and the like) pass through.
    """
    def on_set(parameters) -> SetParametersResult:
        candidate = dict(values)
        candidate.update({p.name: p.value for p in parameters if p.name in values})
        try:
            check(candidate)
        except ValueError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def post_set(parameters) -> None:
        changed = {p.name: p.value for p in parameters if p.name in values}
        if changed:
            values.update(changed)
            apply(dict(values))

    node.add_on_set_parameters_callback(on_set)
    node.add_post_set_parameters_callback(post_set)

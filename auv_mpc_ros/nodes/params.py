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
Parameter table of the ROS nodes: descriptions, ranges and read-only flags.

The numbers themselves live in ``config/auv_mpc.yaml`` (read through
:mod:`auv_mpc_ros.core.config`); this table only says what each parameter
means, which values rclpy may accept and whether a change needs a restart.
Also here: the helpers that run the nodes (:func:`run_node`, :func:`spin_until`,
:func:`params_files`).
"""

import ctypes
from dataclasses import dataclass, replace
import gc
import math
import os
from pathlib import Path
import re
import signal
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import default_params_file, load_params, PACKAGE, \
    PARAMS_FILE_NAME, read_params_file, unknown_parameters
from auv_mpc_ros.core.guide import GUIDANCE_NODE
from auv_mpc_ros.core.plants import actuator_limits
from auv_mpc_ros.nodes import qos
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
import rclpy
from rclpy.exceptions import InvalidNamespaceException, InvalidNodeNameException, \
    InvalidParameterTypeException, InvalidParameterValueException
from rclpy.executors import Executor
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

PLANT_NODE = 'plant_simulator'
_ANGLE = 2.0 * math.pi
#: Wall seconds between two looks at the stop flag while a node spins (shutdown latency).
_STOP_POLL = 0.1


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


def _ro(kind: type, description: str, low=None, high=None) -> ParamSpec:
    return ParamSpec(kind, description, low, high, read_only=True)


_UNDESCRIBED = 'see config/auv_mpc.yaml'
_LOCKSTEP = 'sim-time lockstep: step on each control instant published by the plant ' \
    '(controllers step on odometry arrival instead of their timer)'

#: The state checks of core/state_integrity.py, shared by every node ("/**"); the controllers
#: use them.
_STATE_INTEGRITY_SPECS: Dict[str, ParamSpec] = {
    'plausibility.position_max': ParamSpec(float, 'largest plausible |north|, |east| (m)',
                                           1.0, 1e9),
    'plausibility.depth_min': ParamSpec(float, 'shallowest plausible depth (m, negative: above '
                                        'the surface)', -1e3, 0.0),
    'plausibility.depth_max': ParamSpec(float, 'deepest plausible depth (m)', 1.0, 1e5),
    'plausibility.speed_max': ParamSpec(float, 'largest plausible |u| (m/s)', 0.1, 100.0),
    'plausibility.cross_speed_max': ParamSpec(float, 'largest plausible |v|, |w| (m/s)',
                                              0.1, 100.0),
    'plausibility.rate_max': ParamSpec(float, 'largest plausible |p|, |q|, |r| (rad/s)',
                                       0.1, 100.0),
    'plausibility.fin_max': ParamSpec(float, 'largest plausible fin position (rad)', 0.01,
                                      math.pi),
    'plausibility.thrust_min': ParamSpec(float, 'lowest plausible thrust (N)', -1e4, 0.0),
    'plausibility.thrust_max': ParamSpec(float, 'highest plausible thrust (N)', 0.01, 1e4),
    'state_integrity.future_tolerance': ParamSpec(float, 'seconds a state stamp may lead the '
                                                  "controller's clock", 0.0, 3600.0),
    'state_integrity.restart_jump': ParamSpec(float, 'smallest backward stamp jump that may be '
                                              'a restarted plant (s)', 0.0, 1e6),
    'state_integrity.restart_messages': ParamSpec(int, 'consecutive states on the earlier '
                                                  'timeline that confirm a restart', 1, 1000),
    'state_integrity.restart_persistence': ParamSpec(float, 'least steady time the earlier '
                                                     'timeline lasts to confirm a restart (s)',
                                                     0.0, 3600.0),
    'state_integrity.reset_interval': ParamSpec(float, 'least steady time between two '
                                                'controller resets (s)', 0.0, 3600.0),
}

_DIAGNOSTICS_PERIOD = _ro(
    float, 'wall time between two /diagnostics statuses (s); a controller reports a change '
    'of level at once', 0.01, 3600.0)

PLANT_SPECS: Dict[str, ParamSpec] = {
    'diagnostics_period': _DIAGNOSTICS_PERIOD,
    'plant': _ro(str, 'plant model: linear (the paper decoupled models) or remus100 (6-DOF)'),
    'integration_step': _ro(float, 'fixed integration step (s)', 1e-4, 0.2),
    'publish_rate': _ro(float, 'odometry rate in real-time mode (Hz)', 0.1, 1000.0),
    'seed': _ro(int, 'sensor-noise generator seed', 0, 2 ** 31 - 1),
    'initial.depth': _ro(float, 'initial depth (m, positive down)', 0.0, 1000.0),
    'initial.heading': _ro(float, 'initial compass heading (rad, clockwise from north)',
                           -_ANGLE, _ANGLE),
    'initial.speed': _ro(float, 'initial surge speed (m/s)', 0.0, 5.0),
    'vehicle': _ro(str, 'vehicle file: a path or the name of a shipped one (remus100, '
                   'remus100-nomunk); its 6-DOF parameters and actuator limits'),
    'current.speed': _ro(float, 'horizontal ocean current (m/s)', 0.0, 5.0),
    'current.direction': _ro(float, 'direction the current flows towards (rad, clockwise '
                             'from north)', -_ANGLE, _ANGLE),
    'current.vertical': _ro(float, 'vertical current (m/s, positive down)', -5.0, 5.0),
    'noise.position_std': _ro(float, 'position noise std (m)', 0.0, 100.0),
    'noise.angle_std': _ro(float, 'Euler angle noise std (rad)', 0.0, 1.0),
    'noise.linear_velocity_std': _ro(float, 'body velocity noise std (m/s)', 0.0, 10.0),
    'noise.angular_velocity_std': _ro(float, 'body rate noise std (rad/s)', 0.0, 10.0),
    'hydrodynamic_scale': _ro(float, 'factor on every hydrodynamic coefficient', 0.1, 10.0),
    'net_buoyancy': _ro(float, 'buoyancy minus weight of remus100 (N); 0 = neutral trim',
                        -100.0, 100.0),
    'lockstep': _ro(bool, _LOCKSTEP + '; the plant publishes /clock'),
    'control_period': _ro(float, 'lockstep: simulated time between control instants (s); '
                          "must equal the controllers' control_period", 0.01, 10.0),
    'lockstep_timeout': _ro(float, 'lockstep: wall time to wait for the commands of an '
                            'instant before advancing without them (s)', 0.01, 3600.0),
    'lockstep_subscribers': _ro(int, 'lockstep: odom subscriptions to wait for before the '
                                'first instant (any: also a publisher on each lockstep '
                                "axis's command topic)", 0, 1000),
    'lockstep_axes': _ro(list, 'lockstep: axes whose command the plant waits for at each '
                         'instant (speed, steering, depth)'),
    'command_stale_periods': ParamSpec(float, 'control periods without a command on an '
                                       'actuator before the vehicle failsafe', 1.0, 1e6),
    'vehicle_failsafe.thrust': ParamSpec(float, 'thrust of the vehicle failsafe (N)',
                                         -100.0, 100.0),
    'vehicle_failsafe.rudder': ParamSpec(float, 'rudder of the vehicle failsafe (rad)',
                                         -1.0, 1.0),
    'vehicle_failsafe.stern_plane': ParamSpec(float, 'stern plane of the vehicle failsafe '
                                              '(rad; negative = rise)', -1.0, 1.0),
    **_STATE_INTEGRITY_SPECS,
}

_CONTROLLER_SPECS: Dict[str, ParamSpec] = {
    'diagnostics_period': _DIAGNOSTICS_PERIOD,
    'control_period': _ro(float, 'MPC sample time Ts and timer period (s)', 0.01, 10.0),
    'model.actuator_time_constant': _ro(float, 'actuator lag in the MPC model (s); 0 = none',
                                        0.0, 10.0),
    'mpc.laguerre_pole': _ro(float, 'discrete Laguerre pole a, 0 <= a < 1', 0.0, 0.99),
    'mpc.laguerre_terms': _ro(int, 'number N of Laguerre terms', 1, 50),
    'mpc.prediction_horizon': _ro(int, 'prediction horizon Np (samples)', 1, 1000),
    'mpc.output_weight': ParamSpec(float, 'weight Q on the tracking error', 1e-9, 1e9),
    'mpc.input_rate_weight': ParamSpec(float, 'weight R_L on the input moves', 1e-9, 1e9),
    'continuous.laguerre_pole': _ro(float, 'continuous Laguerre pole p (1/s), design report',
                                    1e-3, 100.0),
    'continuous.prediction_time': _ro(float, 'continuous prediction time Tp (s), design '
                                      'report', 0.1, 1000.0),
    'lockstep': _ro(bool, _LOCKSTEP),
    'failsafe.stale_periods': ParamSpec(float, 'control periods without a valid state '
                                        'before the failsafe command', 1.0, 1000.0),
    'failsafe.hold_periods': ParamSpec(float, 'control periods without a valid state before '
                                       'the last command is held', 1.0, 1000.0),
    'failsafe.setpoint_wait': ParamSpec(float, 'steady seconds with a state but no set point '
                                        'nor set-point publisher before the current output is '
                                        'held', 0.0, 3600.0),
    **_STATE_INTEGRITY_SPECS,
    'limits.follow_vehicle': _ro(bool, "limits.input_min/max are the vehicle's actuator "
                                 'limits (plant_simulator.vehicle) when the launcher or '
                                 'auv_mpc_sim matches the controllers to the plant'),
}
#: Controller parameters a params file may leave out (the core then does without).
_OPTIONAL_SPECS: Dict[str, ParamSpec] = {
    'estimator.enabled': _ro(bool, 'steady-state Kalman filter of the measured state, with '
                             'an input-disturbance state'),
    'estimator.process_std': _ro(float, 'estimator process noise std per state and sample '
                                 "(the state's unit)", 0.0, 1e3),
    'estimator.disturbance_std': _ro(float, 'estimator input-disturbance std per sample '
                                     '(input unit)', 0.0, 1e3),
    'estimator.current_std': _ro(float, 'estimator current-state std per sample (m/s); '
                                 '0 = no current state', 0.0, 10.0),
    'limits.attitude_first_sample': _ro(int, 'depth: first prediction sample of the pitch '
                                        'limit', 1, 1000),
    'mpc.error_max': _ro(float, 'set-point governor: largest output error the MPC acts on '
                         '(0 = none)', 0.0, 1e9),
    'model.drag_coefficient': _ro(float, 'speed: quadratic surge drag C (N/(m/s)^2); the '
                                  'model damping is then 2 C u at each scheduled speed',
                                  0.0, 1e4),
    'model.vehicle': _ro(str, 'vehicle file whose linearisation is the remus100 model '
                         '(set by the launcher from plant_simulator.vehicle)'),
    'continuous.input_constraint_samples': _ro(int, 'continuous MPC: samples of the plan '
                                               'with input and rate limits', 1, 1000),
    'controller.kind': _ro(str, 'control law: mpc (Laguerre MPC) or classical (PID autopilot, '
                           'classical.*)'),
    'mpc.form': _ro(str, 'MPC form: discrete (Laguerre DMPC) or continuous (eq. 14-15 of '
                    'the paper flown at control_period, continuous.*)'),
    'classical.bandwidth': _ro(float, 'classical: closed-loop natural frequency of the (inner) '
                               'loop (rad/s)', 1e-3, 100.0),
    'classical.damping': _ro(float, 'classical: closed-loop damping ratio', 1e-3, 10.0),
    'classical.integral_ratio': _ro(float, 'classical: K_i = ratio x bandwidth x K_p',
                                    0.0, 10.0),
    'classical.anti_windup': _ro(bool, 'classical: conditional integration at the limits'),
    'classical.outer_ratio': _ro(float, 'classical depth: depth-loop over pitch-loop '
                                 'bandwidth', 1e-3, 1.0),
    'classical.reference_bandwidth': _ro(float, 'classical heading: reference-model natural '
                                         'frequency (rad/s)', 1e-3, 100.0),
    'classical.turn_rate_max': _ro(float, 'classical heading: reference turn-rate limit '
                                   '(rad/s)', 1e-3, 10.0),
}
#: Specs of parameter families: every name that starts with the key.
_FAMILY_SPECS: Dict[str, ParamSpec] = {
    'estimator.measurement_std.': _ro(float, 'estimator: sensor noise std of this model '
                                      "state (the state's unit)", 0.0, 1e3),
    'mpc.increment_weight.': _ro(float, 'weight on the squared per-sample increment of this '
                                 'model state (ride quality)', 0.0, 1e12),
}
_SPEED_LIMITS = {
    'limits.input_min': ParamSpec(float, 'lowest thrust command (N)', -100.0, 100.0),
    'limits.input_max': ParamSpec(float, 'highest thrust command (N)', -100.0, 100.0),
    'limits.input_rate_max': ParamSpec(float, 'largest thrust change per period (N)',
                                       1e-6, 100.0),
}
_FIN_LIMITS = {
    'limits.input_min': ParamSpec(float, 'lowest fin command (rad)', -1.0, 1.0),
    'limits.input_max': ParamSpec(float, 'highest fin command (rad)', -1.0, 1.0),
    'limits.input_rate_max': ParamSpec(float, 'largest fin change per period (rad)',
                                       1e-6, 1.0),
}
_AXIS_SPECS: Dict[str, Dict[str, ParamSpec]] = {
    'speed': {
        'model.source': _ro(str, 'speed model: vehicle (mass, drag and lag set from the vehicle '
                            'file by the launcher and auv_mpc_sim) or identified (the '
                            'model.* values as given, e.g. by auv_mpc_identify)'),
        'model.mass': _ro(float, "surge mass m - X_u' (kg)", 0.1, 1e4),
        'model.damping': _ro(float, 'linear surge damping R (kg/s)', 0.0, 1e4),
        'model.thrust_deduction': _ro(float, 'thrust deduction t_p', 0.0, 0.99),
        'model.schedule_speeds': _ro(list, 'surge speeds (m/s) of the speed designs (used '
                                     'with model.drag_coefficient)'),
        **_SPEED_LIMITS,
        'failsafe.command': ParamSpec(float, 'thrust while the state is stale (N)',
                                      -100.0, 100.0),
        'setpoint.min': ParamSpec(float, 'lowest accepted speed set point (m/s)', 0.0, 5.0),
        'setpoint.max': ParamSpec(float, 'highest accepted speed set point (m/s)', 0.0, 5.0),
    },
    'steering': {
        'model.source': _ro(str, 'MPC model: paper (the printed matrices), remus100 '
                            '(its linearisation) or identified (model.identified_file)'),
        'model.identified_file': _ro(str, 'identified_models.yaml of auv_mpc_identify '
                                     '(model.source identified)'),
        'model.schedule_speeds': _ro(list, 'surge speeds (m/s) of the remus100 designs the '
                                     'controller switches between (nearest to u)'),
        **_FIN_LIMITS,
        'failsafe.command': ParamSpec(float, 'rudder while the state is stale (rad)',
                                      -1.0, 1.0),
    },
    'depth': {
        'model.source': _ro(str, 'MPC model: paper (the printed matrices), remus100 '
                            '(its linearisation) or identified (model.identified_file)'),
        'model.identified_file': _ro(str, 'identified_models.yaml of auv_mpc_identify '
                                     '(model.source identified)'),
        'model.schedule_speeds': _ro(list, 'surge speeds (m/s) of the remus100 designs the '
                                     'controller switches between (nearest to u)'),
        **_FIN_LIMITS,
        'limits.pitch_max': ParamSpec(float, 'pitch limit over the horizon (rad)', 0.01, 1.5),
        'limits.depth_min': ParamSpec(float, 'shallowest depth over the horizon (m)',
                                      0.0, 1000.0),
        'limits.depth_min_penalty': ParamSpec(float, 'slack weight of the depth_min limit',
                                              1e-6, 1e12),
        'setpoint.min': ParamSpec(float, 'shallowest accepted depth set point (m)', 0.0, 1e3),
        'setpoint.max': ParamSpec(float, 'deepest accepted depth set point (m)', 0.0, 1e3),
        'failsafe.command': ParamSpec(float, 'stern plane while the state is stale or the '
                                      'vehicle is outside its envelope (rad; negative = rise)',
                                      -1.0, 1.0),
        'envelope.abort_pitch': ParamSpec(float, '|pitch| that puts the depth axis in '
                                          'failsafe (rad)', 0.01, 1.5),
        'envelope.depth_margin': ParamSpec(float, 'depth below setpoint.max that puts the '
                                           'depth axis in failsafe (m)', 0.0, 1e3),
        'envelope.pitch_hysteresis': ParamSpec(float, 'control resumes below abort_pitch '
                                               'minus this (rad)', 0.0, 1.5),
        'envelope.depth_hysteresis': ParamSpec(float, 'control resumes above setpoint.max + '
                                               'depth_margin minus this (m)', 0.0, 1e3),
    },
}


GUIDANCE_SPECS: Dict[str, ParamSpec] = {  # the guidance node (docs/guidance.md)
    'control_period': _ro(float, "guidance period: the autopilots' control period (s)",
                          0.01, 10.0),
    'lockstep': _ro(bool, 'sim-time lockstep: step on each odometry instant of the plant'),
    'law': ParamSpec(str, "guidance law: alos (adaptive LOS, removes a current's offset) or "
                     'los (plain LOS)'),
    'lookahead': ParamSpec(float, 'LOS lookahead distance (m)', 0.1, 1000.0),
    'adaptation_gain': ParamSpec(float, 'ALOS crab-angle adaptation gain (rad/(m s))',
                                 0.0, 1.0),
    'switch_distance': ParamSpec(float, 'next leg when the along-track distance left is '
                                 'below this (m)', 0.0, 1000.0),
    'dive_angle': ParamSpec(float, 'steepest depth ramp along a leg (rad)', 0.01, 1.5),
    'max_crab': ParamSpec(float, 'bound of the crab-angle estimate (rad)', 0.01, 1.5),
    'capture_distance': ParamSpec(float, 'the crab adapts once the cross-track error is '
                                  'within this (m)', 0.01, 1000.0),
    'path_speed': ParamSpec(float, 'speed of the legs of a mission/path message (m/s)',
                            0.0, 5.0),
    'mission_file': _ro(str, 'mission file (YAML or CSV) flown from the start; empty: wait '
                        'for mission/path'),
    'cross_track_warn': ParamSpec(float, '/diagnostics WARN above this cross-track error (m)',
                                  0.0, 1000.0),
}


def describe(node: str, name: str) -> Optional[ParamSpec]:
    """Return the spec of parameter ``name`` of ``node``, or None if the table lacks it."""
    spec = node_specs(node).get(name)
    if spec is None and node != PLANT_NODE:
        spec = _OPTIONAL_SPECS.get(name) or next(
            (family for prefix, family in _FAMILY_SPECS.items() if name.startswith(prefix)),
            None)
    return spec


def node_specs(node: str) -> Dict[str, ParamSpec]:
    """Return the parameter table of ``node`` (plant_simulator or <axis>_controller)."""
    if node == PLANT_NODE:
        return PLANT_SPECS
    if node == GUIDANCE_NODE:
        return GUIDANCE_SPECS
    for axis in AXES:
        if node == node_name(axis):
            return {**_CONTROLLER_SPECS, **_AXIS_SPECS[axis]}
    raise ValueError(f'no parameter table for node {node!r}')


def installed_params_file() -> Path:
    """
    Return the package's own ``config/auv_mpc.yaml``, found through the ament index.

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
            return default_params_file()
        share = Path(sys.prefix) / 'share' / PACKAGE
    return share / 'config' / PARAMS_FILE_NAME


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
    (:func:`envelope_ranges`).  A params-file entry the table does not
    describe yet is declared read-only with its type only.  Raises
    :class:`ParameterError` naming the parameter when a value is out of range
    or of the wrong type.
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
        spec = describe(table_name, name) or ParamSpec(type(defaults[name]), _UNDESCRIBED,
                                                       read_only=True)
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


def params_files(args: Optional[Sequence[str]] = None) -> List[str]:
    """Return the ``--params-file`` paths among the ROS arguments of ``args`` (or sys.argv)."""
    args = list(sys.argv if args is None else args)
    files, in_ros_args = [], False
    for i, arg in enumerate(args):
        if arg == '--ros-args':
            in_ros_args = True
        elif arg == '--':
            in_ros_args = False
        elif in_ros_args and arg == '--params-file' and i + 1 < len(args):
            files.append(args[i + 1])
    return files


def error_line(error: BaseException) -> str:
    """Return ``error`` as one line, without rcl's ``, at /path/file.c:123`` trail."""
    text = ' '.join(str(error).split())
    return re.sub(r',? at [^ ,]+\.c:\d+', '', text)


def check_ros_arguments(args: Optional[Sequence[str]] = None) -> None:
    """
    Check the params files and the namespace remapping among the ROS arguments.

    What rcl would refuse with a traceback-prone error and log lines of its own
    is refused here first, with one message (ValueError or OSError naming the
    file or the namespace).  ``args`` defaults to sys.argv.
    """
    args = list(sys.argv if args is None else args)
    for path in params_files(args):
        read_params_file(path)
    for i, arg in enumerate(args[:-1]):
        rule = args[i + 1]
        if arg in ('-r', '--remap') and rule.split(':=')[0].rsplit(':', 1)[-1] == '__ns':
            qos.checked_namespace(rule.split(':=', 1)[-1])


#: Environment variable naming the launcher process of a node it started (``--processes``).
LAUNCHER_PID_ENV = 'AUV_MPC_LAUNCHER_PID'
_PR_SET_PDEATHSIG = 1  # prctl(2) option: the signal a process gets when its parent dies


def stop_with_launcher() -> None:
    """
    End this node (SIGTERM) when the launcher that started it dies, however it dies.

    A child of ``auv_mpc_launch --processes`` runs in a session of its own (a
    Ctrl-C in the terminal reaches only the launcher, which stops its children
    itself), so a launcher killed with SIGKILL would leave a vehicle flying with
    nobody watching.  Linux only (prctl); no effect without :data:`LAUNCHER_PID_ENV`.
    """
    launcher = os.environ.get(LAUNCHER_PID_ENV, '')
    if not launcher.isdigit() or not sys.platform.startswith('linux'):
        return
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != int(launcher):  # it died before the prctl
        os.kill(os.getpid(), signal.SIGTERM)


def run_node(factory: Callable[..., Node], name: str, args=None) -> int:
    """
    Spin the node ``factory()`` builds until SIGINT / SIGTERM; return the exit code.

    The Jazzy pattern (``rclpy.init``, spin, destroy, ``try_shutdown``), plus
    one line on stderr and exit code 1 when the ROS arguments (params file,
    remapping, namespace) or a parameter are invalid.  The node spins on rclpy's
    EventsExecutor (a lockstep step across processes costs half the CPU of the
    SingleThreadedExecutor's wait-set rebuilding).  The signals only set a
    flag that the spin loop polls: rclpy's default handler would raise
    KeyboardInterrupt wherever the interpreter happens to be (in a callback,
    or in a garbage-collected rclpy Task's ``__del__``, which prints
    "Exception ignored ... Traceback") and shut the context down under a
    running callback.
    """
    stop = []
    previous = {signum: signal.signal(signum, lambda *_: stop.append(True))
                for signum in (signal.SIGINT, signal.SIGTERM)}
    stop_with_launcher()
    executor = node = None
    try:
        check_ros_arguments(args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        node = factory()
        executor = EventsExecutor()
        executor.add_node(node)
        gc.freeze()  # the start-up objects live as long as the node: no collector scans them
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=_STOP_POLL)
    except (OSError, ValueError, _rclpy.RCLError, InvalidNamespaceException,
            InvalidNodeNameException) as error:  # ParameterError is a ValueError
        print(f'{name}: {error_line(error)}', file=sys.stderr)
        return 1
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    return 0


def spin_until(executor: Executor, predicate: Callable[[], bool], timeout: float) -> bool:
    """Spin ``executor`` until ``predicate()`` holds or ``timeout`` wall seconds pass."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.02)
    return True

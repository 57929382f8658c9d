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
The rules a controller node's parameters keep: at start, and on each change while it flies.

Pure (no node): a ValueError names the parameter; the node turns it into a
:class:`~auv_mpc_ros.nodes.params.ParameterError` at start and into a refused
``set_parameters`` later.
"""

import math
from typing import Mapping, Optional

from auv_mpc_ros.core.autopilot import AxisController, build_axis_controller
from auv_mpc_ros.core.envelope import ENVELOPE_CHECKS, ENVELOPES
from auv_mpc_ros.core.state_integrity import freshness, PlausibilityBounds, StampRules
from auv_mpc_ros.core.vehicle import VehicleState


def check_controller_params(axis: str, params: Mapping) -> AxisController:
    """
    Build the controller of ``axis`` and check the node's own cross-field rules.

    ``failsafe.command`` within the input limits; ``failsafe.hold_periods`` <=
    ``failsafe.stale_periods``; valid ``plausibility.*`` and ``state_integrity.*``;
    for depth, an envelope outside the MPC's pitch limit with a hysteresis that
    lets control resume.  Returns the controller; ValueError naming the parameter.
    """
    controller = build_axis_controller(axis, params)
    command, low, high = (params['failsafe.command'], params['limits.input_min'],
                          params['limits.input_max'])
    if not low <= command <= high:
        raise ValueError(f"parameter 'failsafe.command' ({command}) must lie within "
                         f'[limits.input_min, limits.input_max] = [{low}, {high}]')
    freshness(0.0, params['control_period'], params['failsafe.hold_periods'],
              params['failsafe.stale_periods'])
    PlausibilityBounds.from_params(params)
    StampRules.from_params(params)
    ENVELOPE_CHECKS.get(axis, lambda params: None)(params)
    return controller


def check_change(axis: str, params: Mapping, setpoint: Optional[float],
                 state: Optional[VehicleState]) -> None:
    """
    Check new ``params`` of a flying node: its rules, and the set point and state in force.

    :param setpoint: the set point in force (None: none yet); it must lie within
        the new ``setpoint.min`` / ``setpoint.max``.
    :param state: the newest state (None: none yet); for depth, it must lie within
        the new envelope.
    """
    check_controller_params(axis, params)
    low, high = params.get('setpoint.min', -math.inf), params.get('setpoint.max', math.inf)
    if setpoint is not None and not low <= setpoint <= high:
        raise ValueError(f'the set point in force, {setpoint}, lies outside the new '
                         f'[setpoint.min, setpoint.max] = [{low}, {high}]: publish a set '
                         'point inside it first')
    envelope = ENVELOPES.get(axis)
    if envelope is not None and state is not None:
        reason = envelope(params, state, False)
        if reason:
            raise ValueError(f'the vehicle would be outside the new envelope ({reason})')

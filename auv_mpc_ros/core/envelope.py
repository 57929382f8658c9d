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
Envelope protection: when an axis leaves MPC control for its failsafe command.

The depth axis of an open-loop unstable vehicle aborts beyond
``envelope.abort_pitch`` (REMUS shuts its mission down beyond 30 deg) or below
its rated depth plus a margin, and resumes only well inside again
(hysteresis).  Pure functions of the parameters and the state, shared by the
nodes and any headless user.
"""

from typing import Callable, Dict, Mapping

from .vehicle import VehicleState


def depth_envelope(params: Mapping, state: VehicleState, engaged: bool) -> str:
    """
    Say why the vehicle is outside the depth axis' envelope ('' when inside).

    Outside: |pitch| > ``envelope.abort_pitch`` or depth > ``setpoint.max`` +
    ``envelope.depth_margin``; once ``engaged``, both thresholds are lowered by
    their hysteresis, so control resumes only well inside.
    """
    abort_pitch = params['envelope.abort_pitch']
    deepest = params['setpoint.max'] + params['envelope.depth_margin']
    if engaged:
        abort_pitch -= params['envelope.pitch_hysteresis']
        deepest -= params['envelope.depth_hysteresis']
    if abs(state.pitch) > abort_pitch:
        return f'|pitch| {abs(state.pitch):.4f} rad above {abort_pitch:.4f} rad'
    if state.down > deepest:
        return f'depth {state.down:.2f} m below {deepest:.2f} m'
    return ''


def check_depth_envelope(params: Mapping) -> None:
    """Check the depth envelope parameters against the MPC's pitch limit; ValueError."""
    if not params['envelope.abort_pitch'] - params['envelope.pitch_hysteresis'] \
            > params['limits.pitch_max']:
        raise ValueError("parameters 'envelope.abort_pitch' - 'envelope.pitch_hysteresis' "
                         "must exceed 'limits.pitch_max' (the MPC's own pitch limit), got "
                         f"{params['envelope.abort_pitch']} - "
                         f"{params['envelope.pitch_hysteresis']} <= {params['limits.pitch_max']}")
    if not params['envelope.depth_hysteresis'] < params['envelope.depth_margin']:
        raise ValueError("parameter 'envelope.depth_hysteresis' must be below "
                         "'envelope.depth_margin' (control must resume below setpoint.max), "
                         f"got {params['envelope.depth_hysteresis']} >= "
                         f"{params['envelope.depth_margin']}")


#: Envelope protection per axis: reason to be outside (params, state, engaged) -> str.
ENVELOPES: Dict[str, Callable[[Mapping, VehicleState, bool], str]] = {'depth': depth_envelope}
#: Parameter checks of each axis' envelope (ValueError naming the parameter).
ENVELOPE_CHECKS: Dict[str, Callable[[Mapping], None]] = {'depth': check_depth_envelope}

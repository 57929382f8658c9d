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

"""The failsafe decisions without ROS: precedence, entries, envelope hysteresis, commands."""

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.control_law import StepStatus
from auv_mpc_ros.core.failsafe import Failsafe, failsafe_command, FailsafeMode, hold_command
from auv_mpc_ros.core.state_integrity import Freshness, SlewGuard
from auv_mpc_ros.core.vehicle import VehicleState
import pytest

PARAMS = load_params()['depth_controller']
INSIDE = VehicleState(u=1.54, down=10.0)


def _outside_by(margin: float) -> VehicleState:
    return VehicleState(u=1.54, down=10.0, pitch=PARAMS['envelope.abort_pitch'] + margin)


def test_a_stale_state_comes_before_a_second_publisher_before_the_envelope():
    mode = FailsafeMode('depth')
    outside = _outside_by(0.01)
    stale_after = PARAMS['failsafe.stale_periods'] * PARAMS['control_period']
    failsafe, reason = mode.reason(PARAMS, Freshness.FAILSAFE, 2.5, outside, ['two publishers'])
    assert failsafe is Failsafe.STALE and f'more than {stale_after:.2f} s' in reason
    assert mode.reason(PARAMS, Freshness.FRESH, 0.0, outside, ['a', 'b']) == \
        (Failsafe.PUBLISHERS, 'a; b')
    assert mode.reason(PARAMS, Freshness.HOLD, 0.5, outside, [])[0] is Failsafe.ENVELOPE
    assert mode.reason(PARAMS, Freshness.FRESH, 0.0, INSIDE, []) == (None, '')
    # The speed and steering axes have no envelope.
    assert FailsafeMode('speed').reason(PARAMS, Freshness.FRESH, 0.0, outside, []) == (None, '')


def test_entries_count_entries_not_changes_of_reason_and_the_envelope_has_hysteresis():
    mode = FailsafeMode('depth')
    just_inside = _outside_by(-0.5 * PARAMS['envelope.pitch_hysteresis'])
    assert mode.reason(PARAMS, Freshness.FRESH, 0.0, just_inside, []) == (None, '')
    assert mode.enter(Failsafe.ENVELOPE) and not mode.enter(Failsafe.ENVELOPE)
    assert mode.enter(Failsafe.STALE) and mode.entries == 1
    # Engaged: the same state is still outside until it is well inside.
    assert mode.reason(PARAMS, Freshness.FRESH, 0.0, just_inside, [])[0] is Failsafe.ENVELOPE
    assert mode.leave() is Failsafe.STALE and mode.active is None
    assert mode.enter(Failsafe.PUBLISHERS) and mode.entries == 2


def test_the_failsafe_and_the_held_command_keep_the_rate_limit():
    guard = SlewGuard(PARAMS['limits.input_min'], PARAMS['limits.input_max'],
                      PARAMS['limits.input_rate_max'])
    held = hold_command(PARAMS, guard, 0.05, 0.7)
    assert held.input == 0.05 and held.status is StepStatus.FALLBACK
    assert 'no valid state for 0.70 s' in held.message
    guard.reset(0.3)
    result = failsafe_command(PARAMS, guard, 0.3, 'stale')
    assert result.input == pytest.approx(0.3 - PARAMS['limits.input_rate_max'])
    assert result.message == 'failsafe: stale' and guard.last == result.input
    assert hold_command(PARAMS, guard, 0.0, 0.7).input == result.input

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

"""The state-integrity core without ROS: plausibility, stamp order, freshness, slew guard."""

import math

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.state_integrity import Freshness, freshness, PlausibilityBounds, \
    SlewGuard, StampGate, StampRules, Verdict
from auv_mpc_ros.core.vehicle import VehicleState
from hypothesis import given, settings, strategies as st
import pytest

NS = 1_000_000_000
MS = NS // 1000
PARAMS = load_params()['depth_controller']
RULES = StampRules.from_params(PARAMS)


def test_the_shipped_bounds_admit_the_vehicle_and_reject_the_attacks():
    bounds = PlausibilityBounds.from_params(PARAMS)
    assert bounds.violation(VehicleState(u=1.54, down=100.0, pitch=0.5, stern_plane=0.237,
                                         thrust=11.0)) == ''
    # The attacks: a twist of 1e6 m/s, fins at 1000 rad, a climb above the surface.
    assert bounds.violation(VehicleState(u=1e6)).startswith('u = 1e+06 outside')
    assert 'stern_plane' in bounds.violation(VehicleState(stern_plane=1000.0))
    assert 'rudder' in bounds.violation(VehicleState(rudder=-1000.0))
    assert 'down' in bounds.violation(VehicleState(down=-50.0))
    assert 'thrust' in bounds.violation(VehicleState(thrust=500.0))
    assert 'q' in bounds.violation(VehicleState(q=10.0))
    assert bounds.violation(VehicleState(w=math.nan)) != ''


def test_bounds_are_checked_and_named():
    with pytest.raises(ValueError, match='plausibility.speed_max'):
        PlausibilityBounds.from_params({k: v for k, v in PARAMS.items()
                                        if k != 'plausibility.speed_max'})
    with pytest.raises(ValueError, match='down'):
        PlausibilityBounds.from_params({**PARAMS, 'plausibility.depth_min': 1.0})
    with pytest.raises(ValueError, match='plausibility.rate_max'):
        PlausibilityBounds.from_params({**PARAMS, 'plausibility.rate_max': math.inf})


def test_a_late_duplicate_stream_is_dropped_and_never_restarts():
    # The attack: every message republished 30 ms late, for 20 s at 50 Hz.
    gate = StampGate(RULES)
    verdicts = []
    for k in range(1000):
        t = 10 * NS + k * 20 * MS
        verdicts.append(gate.admit(t, t, k * 0.02))
        verdicts.append(gate.admit(t - 30 * MS, t, k * 0.02))
    assert verdicts[0::2] == [Verdict.ACCEPT] * 1000
    assert set(verdicts[1::2]) == {Verdict.OUT_OF_ORDER}
    # Even copies a whole second late interleave with the live stream: no restart.
    for k in range(1000, 1100):
        t = 10 * NS + k * 20 * MS
        assert gate.admit(t, t, k * 0.02) is Verdict.ACCEPT
        assert gate.admit(t - 2 * NS, t, k * 0.02) is Verdict.OUT_OF_ORDER
    assert gate.admit(gate.newest, gate.newest, 30.0) is Verdict.DUPLICATE


def test_a_persistent_earlier_timeline_is_a_restart_at_most_once_per_interval():
    # Lockstep: the stamps are sim time, not on the receiver's clock.
    gate = StampGate(StampRules.from_params(PARAMS, stamps_on_receiver_clock=False))
    for k in range(50):
        gate.admit(k * 200 * MS, 0, 0.0)
    assert gate.newest == 49 * 200 * MS
    # The restarted plant repeats its instant 0 while it waits (every 0.02 s): a burst of
    # them is not enough, restart_persistence of them is.
    assert [gate.admit(0, 0, 1.0) for _ in range(5)] == [Verdict.OUT_OF_ORDER] * 5
    verdicts = [gate.admit(0, 0, 1.0 + 0.02 * k) for k in range(1, 40)]
    assert verdicts.index(Verdict.RESTART) == round(RULES.restart_persistence / 0.02) - 1
    restart = 1.0 + RULES.restart_persistence
    assert gate.newest == 0 and gate.admit(200 * MS, 0, restart) is Verdict.ACCEPT
    # A second restart within reset_interval waits for the interval, then happens.
    for k in range(2, 50):
        gate.admit(k * 200 * MS, 0, restart)
    steady = restart + 0.1
    verdicts = [gate.admit(0, 0, steady + 0.1 * k) for k in range(60)]
    assert Verdict.RESTART not in verdicts[:RULES.restart_messages]
    first = verdicts.index(Verdict.RESTART)
    assert steady + 0.1 * first >= restart + RULES.reset_interval - 1e-9


def test_the_old_timeline_coming_back_cancels_a_restart():
    gate = StampGate(StampRules(0.2, 1.0, 3, 0.5, 5.0))
    gate.admit(10 * NS, 10 * NS, 0.0)
    assert gate.admit(NS, 10 * NS, 0.0) is Verdict.OUT_OF_ORDER
    assert gate.admit(NS + MS, 10 * NS, 0.3) is Verdict.OUT_OF_ORDER
    assert gate.admit(10 * NS + MS, 10 * NS, 0.4) is Verdict.ACCEPT  # the old plant lives
    assert gate.admit(NS + 2 * MS, 10 * NS, 0.6) is Verdict.OUT_OF_ORDER  # counting anew
    assert gate.admit(NS + 3 * MS, 10 * NS, 0.8) is Verdict.OUT_OF_ORDER
    assert gate.admit(NS + 4 * MS, 10 * NS, 1.0) is Verdict.OUT_OF_ORDER  # 0.4 s only
    assert gate.admit(NS + 5 * MS, 10 * NS, 1.1) is Verdict.RESTART


def test_a_burst_of_late_copies_is_no_restart():
    gate = StampGate(RULES)
    gate.admit(10 * NS, 10 * NS, 0.0)
    assert {gate.admit(8 * NS + k * 20 * MS, 10 * NS, 0.001 * k) for k in range(20)} == \
        {Verdict.OUT_OF_ORDER}


def test_stamps_ahead_of_the_clock_are_rejected_and_leave_the_gate_as_it_was():
    gate = StampGate(RULES)
    now = 100 * NS
    assert gate.admit(now, now, 0.0) is Verdict.ACCEPT
    assert gate.admit(now + 3600 * NS, now, 0.0) is Verdict.FUTURE  # one hour ahead
    assert gate.newest == now
    assert gate.admit(now + 100 * MS, now, 0.0) is Verdict.ACCEPT  # within the 0.2 s skew
    lockstep = StampGate(StampRules.from_params(PARAMS, stamps_on_receiver_clock=False))
    assert lockstep.admit(3600 * NS, 0, 0.0) is Verdict.ACCEPT


def test_stamp_rules_are_checked():
    with pytest.raises(ValueError, match='restart_messages'):
        StampRules(0.2, 1.0, 0, 0.5, 5.0)
    with pytest.raises(ValueError, match='future_tolerance'):
        StampRules(-1.0, 1.0, 3, 0.5, 5.0)


def test_freshness_is_graded_hold_then_failsafe():
    grade = [freshness(age, 0.2, 3.0, 10.0) for age in (0.0, 0.6, 0.61, 0.8, 2.0, 2.01)]
    assert grade == [Freshness.FRESH, Freshness.FRESH, Freshness.HOLD, Freshness.HOLD,
                     Freshness.HOLD, Freshness.FAILSAFE]
    with pytest.raises(ValueError, match='hold_periods'):
        freshness(0.0, 0.2, 12.0, 10.0)


def test_the_slew_guard_leaves_good_commands_bit_for_bit_and_limits_the_rest():
    guard = SlewGuard(-0.237, 0.237, 0.1)
    assert guard.limit(0.3, 0.05) == pytest.approx(0.15)  # from the actuator, by the rate
    assert guard.limit(0.15 + 0.1, 0.0) == 0.237  # clipped to the range
    value = 0.237 - 0.1 * (1 + 1e-12)  # rounding around the rate: unchanged
    assert guard.limit(value, 0.0) == value
    assert guard.limit(-0.2, 0.0) == pytest.approx(value - 0.1)
    assert guard.limit(math.nan, 0.0) == guard.last == pytest.approx(value - 0.1)
    guard.reset()
    assert guard.limit(-0.2, -0.2) == -0.2
    with pytest.raises(ValueError):
        SlewGuard(1.0, 0.0, 0.1)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(commands=st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1,
                         max_size=30), actuator=st.floats(-1e9, 1e9))
def test_every_guarded_command_keeps_the_limits(commands, actuator):
    guard = SlewGuard(0.0, 11.0, 2.0)
    previous = min(max(actuator, 0.0), 11.0)
    for command in commands:
        out = guard.limit(command, actuator)
        assert 0.0 <= out <= 11.0 and abs(out - previous) <= 2.0 * (1 + 1e-9)
        previous = out

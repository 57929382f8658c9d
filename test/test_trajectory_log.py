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


"""The one schema of a closed-loop log: the headless simulator and the launcher share it."""

from dataclasses import fields
import math

from auv_mpc_ros.core.simulation import run_scenario, Trajectory
from auv_mpc_ros.core.trajectory_log import empty_log, grown, head, LOG_COLUMNS
import numpy as np
import pytest


def test_every_per_instant_array_of_a_trajectory_is_a_log_column():
    names = {f.name for f in fields(Trajectory)}
    per_instant = set(Trajectory.ARRAYS) - {'time', 'final_state'}
    assert per_instant <= set(LOG_COLUMNS) <= names


def test_empty_log_starts_missing_and_grows_keeping_rows():
    log = empty_log(2)
    assert all(column.shape[0] == 2 for column in log.values())
    assert np.isnan(log['state']).all() and not log['status'].any()
    log['state'][1, 0] = 3.0
    log['status'][1, 0] = 2
    bigger = grown(log)
    assert bigger['state'].shape == (4, log['state'].shape[1])
    assert bigger['state'][1, 0] == 3.0 and bigger['status'][1, 0] == 2
    assert math.isnan(bigger['state'][3, 0]) and bigger['status'].dtype == np.int8
    assert head(bigger, 1)['state'].shape[0] == 1
    with pytest.raises(ValueError):
        empty_log(-1)


def test_the_headless_simulator_logs_in_the_shared_columns():
    trajectory = run_scenario('paper-heading-step', 'linear', duration=1.0)
    for name, (shape, dtype) in LOG_COLUMNS.items():
        column = getattr(trajectory, name)
        assert column.shape == (trajectory.n_steps, *shape)
        assert column.dtype == np.dtype(dtype)
        assert not (column.dtype.kind == 'f' and np.isnan(column).any()), name

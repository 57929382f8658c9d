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
The per-instant columns of a closed-loop log, defined once.

The headless :func:`~auv_mpc_ros.core.simulation.simulate` and the ROS
launcher's mission node both fill these columns, one row per control instant,
and hand them to :class:`~auv_mpc_ros.core.simulation.Trajectory` as keyword
arguments.
"""

import math
import os
from typing import Dict, Tuple

import numpy as np

from .autopilot import AXES
from .vehicle import STATE_FIELDS

#: Column name -> (shape of one row, dtype).  State columns follow
#: :data:`~auv_mpc_ros.core.vehicle.STATE_FIELDS`, per-axis columns
#: :data:`~auv_mpc_ros.core.autopilot.AXES`.
LOG_COLUMNS: Dict[str, Tuple[Tuple[int, ...], type]] = {
    'state': ((len(STATE_FIELDS),), float),
    'measured': ((len(STATE_FIELDS),), float),
    'setpoints': ((len(AXES),), float),
    'commands': ((len(AXES),), float),
    'status': ((len(AXES),), np.int8),
    'solve_time': ((len(AXES),), float),
    'active_constraints': ((len(AXES),), np.int32),
    'slack': ((len(AXES),), float),
}


def row_bytes() -> int:
    """Return the memory one logged control instant takes (bytes)."""
    return sum(int(np.prod(shape)) * np.dtype(dtype).itemsize
               for shape, dtype in LOG_COLUMNS.values())


def empty_log(rows: int) -> Dict[str, np.ndarray]:
    """
    Return the columns of a log of ``rows`` control instants.

    Float columns start as NaN (a row never filled reads as missing), integer
    columns as 0.  ValueError if ``rows`` is negative or the log would take
    more than half of this machine's memory (say, ``--duration 1e12``).
    """
    if rows < 0:
        raise ValueError(f'rows must be >= 0, got {rows}')
    needed, memory = rows * row_bytes(), _memory()
    if needed > memory / 2:
        raise ValueError(f'a log of {rows:.3g} control instants needs {needed / 2**30:.3g} GiB, '
                         f'more than half of the {memory / 2**30:.3g} GiB of this machine; '
                         'give a shorter duration')
    return {name: np.full((rows, *shape), math.nan) if dtype is float
            else np.zeros((rows, *shape), dtype=dtype)
            for name, (shape, dtype) in LOG_COLUMNS.items()}


def _memory() -> float:
    """Return the physical memory of this machine (bytes; inf where unknown)."""
    try:
        return float(os.sysconf('SC_PAGE_SIZE') * os.sysconf('SC_PHYS_PAGES'))
    except (AttributeError, ValueError, OSError):
        return math.inf


def grown(log: Dict[str, np.ndarray]) -> Dict[str, np.ndarray]:
    """Return ``log`` with twice its rows (at least one), the new rows as :func:`empty_log`."""
    rows = next(iter(log.values())).shape[0]
    extra = empty_log(max(rows, 1))
    return {name: np.concatenate([column, extra[name]]) for name, column in log.items()}


def head(log: Dict[str, np.ndarray], rows: int) -> Dict[str, np.ndarray]:
    """Return the first ``rows`` rows of every column (views, not copies)."""
    return {name: column[:rows] for name, column in log.items()}

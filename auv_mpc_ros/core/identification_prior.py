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
The nominal model of a fit: one more start, and a Gaussian prior about it.

``auv_mpc_identify`` gives each fit the model the params file's autopilot flies
at that speed.  :func:`with_model` puts its entries into a parameter vector (a
start); :class:`Prior` weighs the fitted entries' deviations from them (maximum a
posteriori): where the data say little, the fit keeps the nominal.
"""

from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from .greybox import Structure
from .models import LinearModel


def model_entries(structure: Structure) -> List[Tuple[int, int, Optional[int]]]:
    """Return (parameter index, row, column or None for B) of the model's entries."""
    entries = [(i, j) for i, j in structure.free_A] + [(i, None) for i in structure.free_B]
    return [(k, i, j) for k, (i, j) in enumerate(entries)
            if i < structure.size and (j is None or j < structure.size)]


def with_model(structure: Structure, start: np.ndarray, model: LinearModel) -> np.ndarray:
    """Return the parameter vector ``start`` with its entries of A and B taken from ``model``."""
    start = start.copy()
    for k, i, j in model_entries(structure):
        start[k] = model.B[i, 0] if j is None else model.A[i, j]
    return start


@dataclass(frozen=True)
class Prior:
    """
    Gaussian prior of the model entries about a nominal model (maximum a posteriori).

    Each entry's standard deviation is ``width`` times its row's typical rate in the
    data (the nominal's sum of |entry| x spread of what it multiplies) over the spread
    of its own column: the prior bounds each term's share of the row's rate, so a
    nominal zero is as free as a large entry.  Where the data determine an entry far
    better than that, the prior hardly moves it; where they do not (a heave velocity
    buried in its sensor noise), it keeps the nominal instead of one of the models
    that fit the noise as well (a heave mode at -1500 1/s, and an MPC limit cycle).
    """

    indices: np.ndarray
    mean: np.ndarray
    std: np.ndarray

    @classmethod
    def about(cls, structure: Structure, nominal: LinearModel, data: np.ndarray,
              width: float) -> 'Prior':
        spread = np.maximum(data.std(axis=0), 1e-12)
        column = {j: spread[j] for j in range(structure.size)}
        column[None] = spread[structure.n]
        entries = model_entries(structure)
        mean = np.array([nominal.B[i, 0] if j is None else nominal.A[i, j]
                         for _, i, j in entries])
        rate = {i: sum(abs(m) * column[j] for (_, row, j), m in zip(entries, mean)
                       if row == i) for _, i, _ in entries}
        std = np.array([width * max(rate[i], 1e-12) / column[j] for _, i, j in entries])
        return cls(np.array([k for k, _, _ in entries]), mean, std)

    def residuals(self, vector: np.ndarray) -> np.ndarray:
        """Return the standardised deviations of ``vector``'s entries from the nominal."""
        return (vector[self.indices] - self.mean) / self.std

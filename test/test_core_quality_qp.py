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
The hard QPs of a saturated dive, solved by DAQP and checked against two other solvers.

``test/data/saturated_dive_qps.npz`` holds six depth QPs of the "other REMUS-100" (fins
x 0.5, stern plane at its limit) diving in a 0.3 m/s cross current, on which DAQP's
plain dual active-set call returned exit flag -1 ("infeasible") although every row
without a slack holds at the origin: the slack problem is feasible by construction.
Each is H, f, A, bupper, blower in DAQP's form (the first entries of the bounds are
the simple bounds eps >= 0 on the slacks).
"""

from pathlib import Path

from auv_mpc_ros.core.qp import solve_qp
import clarabel
import numpy as np
import pytest
from scipy import sparse
from scipy.optimize import linprog

FIXTURES = np.load(Path(__file__).parent / 'data' / 'saturated_dive_qps.npz')
PROBLEMS = sorted({int(name.split('_')[1]) for name in FIXTURES.files})


def problem(index):
    return tuple(FIXTURES[f'{name}_{index}'] for name in ('H', 'f', 'A', 'bupper', 'blower'))


def clarabel_solution(H, f, A, bupper, blower):
    """Solve the same QP with Clarabel (interior point): A z <= b and the slack bounds."""
    bounds = bupper.size - A.shape[0]
    rows = np.vstack([A, -np.eye(H.shape[0])[:bounds]])
    b = np.concatenate([bupper[bounds:], -blower[:bounds]])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solver = clarabel.DefaultSolver(sparse.csc_matrix(np.triu(H)), f, sparse.csc_matrix(rows), b,
                                    [clarabel.NonnegativeConeT(b.size)], settings)
    return solver.solve()


def test_the_fixtures_are_the_hard_problems_of_a_saturated_dive():
    assert len(PROBLEMS) == 6
    for index in PROBLEMS:
        H, _, A, bupper, _ = problem(index)
        bounds = bupper.size - A.shape[0]
        assert bounds == 2 and H.shape == (7, 7)  # theta and depth slacks, 5 Laguerre terms
        # The stern plane sits at its limit: input rows active at the origin ...
        assert np.isclose(bupper[bounds:][np.all(A[:, :bounds] == 0.0, axis=1)].min(), 0.0,
                          atol=0.04)
        # ... and the predicted pitch leaves its limit by far: large slacks needed.
        assert bupper[bounds:].min() < -5.0


@pytest.mark.parametrize('index', PROBLEMS)
def test_highs_finds_every_slack_problem_feasible(index):
    H, _, A, bupper, blower = problem(index)
    bounds = bupper.size - A.shape[0]
    variable_bounds = [(blower[i], None) for i in range(bounds)] + \
        [(None, None)] * (H.shape[0] - bounds)
    result = linprog(np.zeros(H.shape[0]), A_ub=A, b_ub=bupper[bounds:],
                     bounds=variable_bounds, method='highs')
    assert result.status == 0


@pytest.mark.parametrize('index', PROBLEMS)
def test_daqp_solves_every_slack_problem_as_clarabel_does(index):
    H, f, A, bupper, blower = problem(index)
    solution = solve_qp(H, f, A, bupper, blower)
    assert solution is not None  # never "infeasible"
    z, _ = solution
    bounds = bupper.size - A.shape[0]
    assert np.all(A @ z <= bupper[bounds:] + 1e-9)
    assert np.all(z[:bounds] >= -1e-9)
    reference = clarabel_solution(H, f, A, bupper, blower)
    cost = 0.5 * z @ H @ z + f @ z
    # Problem 0 (136 rad of predicted pitch excess) is at the edge of Clarabel's
    # accuracy: its answer breaks rows by 6e-5 for a 7e-5 lower cost; DAQP's is exact.
    assert str(reference.status) in ('Solved', 'AlmostSolved')
    assert cost == pytest.approx(reference.obj_val, rel=1e-4)
    if str(reference.status) == 'Solved':
        assert cost == pytest.approx(reference.obj_val, rel=1e-7)
        # The Laguerre coefficients (whitened), which set the stern-plane move, agree.
        assert np.allclose(z[bounds:], np.array(reference.x)[bounds:], rtol=0.0, atol=1e-5)

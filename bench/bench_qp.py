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
Benchmark of QP solvers on the constrained depth MPC (how DAQP was chosen).

Records the QPs that the depth controller solves during a 100 m dive on the
paper's linear model (|theta| <= 20 deg binding for most of it), then solves
each with DAQP, quadprog, OSQP and ProxQP (those installed), in the whitened
form the controller uses and in the raw Omega form, and prints the median and
worst solve time and the worst deviation from DAQP's solution.

Run: .venv/bin/python bench/bench_qp.py
"""

import importlib.util
import statistics
import time

from auv_mpc_ros.core import qp
from auv_mpc_ros.core.autopilot import controller_from_params, match_plant
from auv_mpc_ros.core.config import load_params
import numpy as np

INFINITY = 1e30


def record_depth_qps(steps: int = 1000):
    """Run the dive and return the (H, f, A, bupper, blower) of every QP solved."""
    recorded = []
    real_solve = qp.daqp.solve

    def recording_solve(H, f, A, bupper, blower, sense):
        recorded.append((H.copy(), f.copy(), A.copy(), bupper.copy(), blower.copy()))
        return real_solve(H, f, A, bupper, blower, sense)

    qp.daqp.solve = recording_solve
    try:
        params = match_plant(load_params(), 'linear')['depth_controller']
        controller = controller_from_params('depth', params)
        model = controller.model.discretise(controller.settings.sample_time)
        x = np.zeros(model.n_states)
        for _ in range(steps):
            x = model.A @ x + model.B[:, 0] * controller.step(x, 100.0).input
    finally:
        qp.daqp.solve = real_solve
    return recorded, controller


def to_inequalities(A, bupper, blower):
    """Rows G z <= h (simple bounds first, as DAQP orders them)."""
    n_bounds = bupper.size - A.shape[0]
    n = A.shape[1]
    G = np.vstack([np.eye(n)[:n_bounds], A])
    rows_upper = bupper < INFINITY / 2
    rows_lower = blower > -INFINITY / 2
    return np.vstack([G[rows_upper], -G[rows_lower]]), np.concatenate(
        [bupper[rows_upper], -blower[rows_lower]])


def solve_daqp(H, f, A, bupper, blower):
    import daqp
    z, _, flag, _ = daqp.solve(H, f, A, bupper, blower)
    return z if flag == 1 else None


def solve_quadprog(H, f, A, bupper, blower):
    import quadprog
    G, h = to_inequalities(A, bupper, blower)
    return quadprog.solve_qp(H, -f, -G.T, -h)[0]


def solve_osqp(H, f, A, bupper, blower):
    import osqp
    from scipy import sparse
    G, h = to_inequalities(A, bupper, blower)
    problem = osqp.OSQP()
    problem.setup(sparse.csc_matrix(H), f, sparse.csc_matrix(G), -np.inf * np.ones_like(h), h,
                  verbose=False, eps_abs=1e-9, eps_rel=1e-9, max_iter=20000, polishing=True)
    result = problem.solve()
    return result.x if result.info.status_val in (1, 2) else None


def solve_proxqp(H, f, A, bupper, blower):
    import proxsuite
    G, h = to_inequalities(A, bupper, blower)
    n = H.shape[0]
    solver = proxsuite.proxqp.dense.QP(n, 0, G.shape[0])
    solver.settings.eps_abs = 1e-9
    solver.settings.max_iter = 20000
    solver.init(H, f, None, None, G, -1e20 * np.ones_like(h), h)
    solver.solve()
    return solver.results.x


SOLVERS = {'daqp': solve_daqp, 'quadprog': solve_quadprog, 'osqp': solve_osqp,
           'proxqp': solve_proxqp}
#: First-order solvers need thousands of iterations here: time them on fewer problems.
SUBSAMPLE = {'osqp': 10, 'proxqp': 10}
MODULES = {'daqp': 'daqp', 'quadprog': 'quadprog', 'osqp': 'osqp', 'proxqp': 'proxsuite'}


def unwhiten(problem, U, n_slack):
    """Write the same QP in the raw variables [eps; eta] (Hessian blockdiag(penalties, Omega))."""
    H, f, A, bupper, blower = problem
    T = np.eye(H.shape[0])
    T[n_slack:, n_slack:] = U  # z = T [eps; eta]
    return T.T @ H @ T, T.T @ f, A @ T, bupper, blower


def main(sample_every: int = 5) -> None:
    problems, controller = record_depth_qps()
    problems = problems[::sample_every]
    U = controller.design.omega_factor
    n_slack = len(controller.state_limits)
    print(f'{len(problems)} depth QPs sampled ({problems[0][2].shape[1]} variables, '
          f'{problems[0][2].shape[0]} constraint rows); cond(Omega) = '
          f'{controller.design.omega_condition_number:.2e}')
    reference = [solve_daqp(*p) for p in problems]
    for form, transform in (('whitened', lambda p: p),
                            ('raw Omega', lambda p: unwhiten(p, U, n_slack))):
        print(f'\n{form} form:')
        print(f'{"solver":10s} {"median us":>10s} {"max us":>10s} {"failures":>9s} '
              f'{"max |dz| vs daqp":>17s}')
        for name, solve in SOLVERS.items():
            if importlib.util.find_spec(MODULES[name]) is None:
                print(f'{name:10s} (not installed)')
                continue
            times, errors, failures = [], [], 0
            every = SUBSAMPLE.get(name, 1)
            for problem, ref in zip(problems[::every], reference[::every]):
                candidate = transform(problem)
                start = time.perf_counter()
                try:
                    z = solve(*candidate)
                except Exception:  # noqa: B902 - a benchmark records any solver failure
                    z = None
                times.append(time.perf_counter() - start)
                if z is None or not np.all(np.isfinite(z)):
                    failures += 1
                    continue
                if form == 'raw Omega':
                    z = z.copy()
                    z[n_slack:] = U @ z[n_slack:]
                errors.append(np.abs(z - ref).max())
            worst = f'{max(errors):.2e}' if errors else 'n/a'
            print(f'{name:10s} {statistics.median(times) * 1e6:10.1f} '
                  f'{max(times) * 1e6:10.1f} {failures:9d} {worst:>17s}')


if __name__ == '__main__':
    main()

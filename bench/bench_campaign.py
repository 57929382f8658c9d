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
Benchmark of campaigns on Dask, and the headline comparison of the contenders.

1. Throughput: ``--runs`` (1000) perturbed 300 s survey runs of the shipped
   discrete MPC (config/campaigns/survey_robustness.yaml's perturbations) on a
   local cluster of 2 single-threaded workers, wall time from before the
   cluster starts to the last row written (start-up included).
   Target: 1000 runs in <= 180 s on a 2-core machine.
2. Speed-up: ``--speedup-runs`` (200) of the same runs on 1 worker and on 2
   workers (each timed from cluster start).  Target: >= 1.8x.
3. Headline: survey_robustness.yaml as shipped (3 contenders x 200 runs on
   remus100); prints the summary table (also written with its figures to
   ``--out``, for docs/campaigns.md).

The load average of the machine is printed before and after each part: the
targets are for an otherwise idle machine.

Run: .venv/bin/python bench/bench_campaign.py [--parts throughput speedup headline]
"""

import argparse
import os
from pathlib import Path
import shutil
import tempfile
import time

from auv_mpc_ros.campaign.cli import _client, run_campaign
from auv_mpc_ros.campaign.plots import plot_campaign
from auv_mpc_ros.campaign.results import (
    summarise, SUMMARY_FILE, summary_markdown, summary_text)
from auv_mpc_ros.campaign.spec import load_spec, spec_from_dict

SPEC = Path(__file__).resolve().parents[1] / 'config' / 'campaigns' / 'survey_robustness.yaml'
THROUGHPUT_TARGET = 180.0
SPEEDUP_TARGET = 1.8


def _load() -> str:
    return '/'.join(f'{value:.2f}' for value in os.getloadavg())


def _timed_campaign(spec, workers: int, folder: Path):
    """Fly ``spec`` on a fresh local cluster of ``workers``; return (seconds, table)."""
    start = time.monotonic()
    client, cluster = _client(None, workers)
    try:
        table = run_campaign(spec, folder, client)
    finally:
        client.close()
        cluster.close()
    return time.monotonic() - start, table


def _discrete_only(runs: int):
    document = dict(load_spec(SPEC).document)
    document.update(name=f'bench-{runs}', runs_per_cell=runs,
                    contenders={'discrete-mpc': {}})
    return spec_from_dict(document)


def throughput(runs: int, scratch: Path) -> None:
    """Part 1: ``runs`` perturbed survey runs on 2 workers, start-up included."""
    print(f'throughput: {runs} perturbed 300 s survey runs, 2 workers (load {_load()})')
    seconds, table = _timed_campaign(_discrete_only(runs), 2, scratch / 'throughput')
    rows = list(table.rows.values())
    failed = sum(row['status'] != 'ok' for row in rows)
    cpu = sum(row.get('cpu_time') or 0.0 for row in rows)
    print(f'  {len(rows)} runs ({failed} failed) in {seconds:.1f} s = '
          f'{len(rows) / seconds:.2f} runs/s; target <= {THROUGHPUT_TARGET:.0f} s for '
          f'1000: {"met" if seconds * 1000 / runs <= THROUGHPUT_TARGET else "NOT met"} '
          f'(load after {_load()})')
    print(f'  CPU time of the runs: {cpu:.1f} s ({cpu / len(rows):.3f} s per run): on 2 idle '
          f'cores the runs alone would take {cpu / 2:.1f} s')


def speedup(runs: int, scratch: Path) -> None:
    """Part 2: the same runs on 1 and on 2 workers."""
    spec = _discrete_only(runs)
    times = {}
    for workers in (1, 2):
        print(f'speed-up: {runs} runs on {workers} worker(s) (load {_load()})')
        times[workers], _ = _timed_campaign(spec, workers, scratch / f'speedup{workers}')
        print(f'  {times[workers]:.1f} s')
    ratio = times[1] / times[2]
    print(f'  2 workers vs 1: {ratio:.2f}x; target >= {SPEEDUP_TARGET}x: '
          f'{"met" if ratio >= SPEEDUP_TARGET else "NOT met"} (load after {_load()})')


def headline(out: Path) -> None:
    """Part 3: the shipped comparison spec, summary printed and written to ``out``."""
    spec = load_spec(SPEC)
    print(f'headline: {spec.name}, {spec.n_runs} runs, 2 workers (load {_load()})')
    if out.exists():
        shutil.rmtree(out)
    seconds, table = _timed_campaign(spec, 2, out)
    rows = list(table.rows.values())
    summary = summarise(rows)
    (out / SUMMARY_FILE).write_text(summary_markdown(summary, spec.name))
    plot_campaign(rows, [p.name for p in spec.perturbations if p.distribution != 'constant'],
                  out)
    print(f'  {len(rows)} runs in {seconds:.1f} s (load after {_load()}); wrote {out}/')
    print(summary_text(summary))


def main() -> None:
    """Run the selected parts and print their figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--parts', nargs='+', default=['throughput', 'speedup', 'headline'],
                        choices=['throughput', 'speedup', 'headline'])
    parser.add_argument('--runs', type=int, default=1000, help='throughput runs')
    parser.add_argument('--speedup-runs', type=int, default=200, help='speed-up runs')
    parser.add_argument('--out', type=Path, default=Path('runs') / 'bench_campaign_headline',
                        help='folder of the headline table, summary and figures')
    args = parser.parse_args()
    print(f'{os.cpu_count()} cores; load average (1/5/15 min) {_load()}')
    with tempfile.TemporaryDirectory() as scratch:
        parts = {'throughput': lambda: throughput(args.runs, Path(scratch)),
                 'speedup': lambda: speedup(args.speedup_runs, Path(scratch)),
                 'headline': lambda: headline(args.out)}
        for part in args.parts:
            parts[part]()


if __name__ == '__main__':
    main()

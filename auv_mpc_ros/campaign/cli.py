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
``auv_mpc_campaign``: fly a campaign spec on Dask and write its table, summary and figures.

Example: ``auv_mpc_campaign config/campaigns/survey_robustness.yaml --out runs/survey/``
starts a local Dask cluster (one single-threaded worker process per core),
flies every run, and writes ``results.parquet``, ``summary.md`` and the PNGs
into ``runs/survey/``.  ``--scheduler tcp://HOST:8786`` flies the same spec on
an existing cluster (its workers need this package installed; start them
with one thread each: ``dask worker tcp://HOST:8786 --nthreads 1``).
Rerunning into the same folder (or ``--resume``) flies only the runs not yet
in the table.
"""

import argparse
import logging
import os
from pathlib import Path
import sys
import time
from typing import Callable, Optional, Sequence, TextIO

from auv_mpc_ros.campaign.results import (
    ResultsTable, summarise, SUMMARY_FILE, summary_markdown, summary_text)
from auv_mpc_ros.campaign.runs import (
    empty_row, fly_index, make_context, STATUS_ERROR, STATUS_OK)
from auv_mpc_ros.campaign.spec import CampaignSpec, load_spec
from auv_mpc_ros.entry_points import INTERRUPTED, run_command

PROGRAM = 'auv_mpc_campaign'
BAR_WIDTH = 30
#: Wall seconds between two rewrites of the results table while runs come in.
WRITE_INTERVAL = 2.0
#: Environment that pins the numerical libraries of the worker processes to one thread.
SINGLE_THREADED = dict.fromkeys(('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS',
                                 'NUMBA_NUM_THREADS'), '1')
#: Seconds to wait for a given scheduler and its first worker.
CONNECT_TIMEOUT = 30.0
#: Seconds without any worker in the cluster before a campaign gives up (its rows are kept).
NO_WORKERS_TIMEOUT = 120.0
#: Seconds between two looks for finished runs, and between two looks at the workers.
POLL_INTERVAL = 0.05
WORKER_CHECK_INTERVAL = 5.0


class CampaignProgress:
    """A one-line progress bar: runs done of the total, failed, elapsed and ETA."""

    def __init__(self, stream: Optional[TextIO], total: int, already: int):
        """Draw on ``stream`` (None: draw nothing) for ``total`` runs, ``already`` done."""
        self._stream = stream
        self.total = total
        self.done = already
        self.failed = 0
        self._already = already
        self._start = time.monotonic()

    def update(self, status: str) -> None:
        """Count one finished run of ``status`` and redraw."""
        self.done += 1
        self.failed += status != STATUS_OK
        if self._stream is None:
            return
        elapsed = time.monotonic() - self._start
        fresh = self.done - self._already
        eta = elapsed / fresh * (self.total - self.done) if fresh else 0.0
        filled = BAR_WIDTH * self.done // max(1, self.total)
        self._stream.write(
            f'\r[{"#" * filled}{"." * (BAR_WIDTH - filled)}] {self.done}/{self.total} runs, '
            f'{self.failed} failed, {_clock(elapsed)} elapsed, ETA {_clock(eta)} ')
        if self.done == self.total:
            self._stream.write('\n')
        self._stream.flush()


def _clock(seconds: float) -> str:
    minutes, seconds = divmod(int(round(seconds)), 60)
    return f'{minutes}:{seconds:02d}'


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROGRAM,
        description='Fly a campaign spec (scenarios x plants x contenders x perturbed runs) on '
                    'Dask; write results.parquet, summary.md and PNG figures.')
    parser.add_argument('spec', type=Path, help='campaign spec (YAML, see docs/campaigns.md)')
    parser.add_argument('--out', type=Path, help='output folder (default: runs/campaign_<name>)')
    parser.add_argument('--scheduler', help='address of an existing Dask scheduler, e.g. '
                        'tcp://HOST:8786 (default: a local cluster)')
    parser.add_argument('--workers', type=int, help='local cluster: worker processes (default: '
                        'one per core)')
    parser.add_argument('--resume', action='store_true', help='continue the campaign in --out '
                        '(an error if it has no results yet; rerunning into the folder '
                        'resumes too)')
    parser.add_argument('--no-plots', action='store_true', help='skip the PNG figures')
    parser.add_argument('--progress', choices=('auto', 'always', 'never'), default='auto',
                        help='progress bar on stderr (auto: only on a terminal)')
    return parser


def _client(scheduler: Optional[str], workers: Optional[int]):
    """Connect to ``scheduler`` or start a local cluster; return (client, cluster or None)."""
    from distributed import Client, LocalCluster
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as error:
            raise ValueError(f'cannot use the Dask scheduler {scheduler}: {error}') from None
        return client, None
    count = workers or os.cpu_count() or 1
    if count < 1:
        raise ValueError(f'--workers must be >= 1, got {count}')
    # Set before the worker processes start: they inherit it (and BLAS reads it at import).
    os.environ.update(SINGLE_THREADED)
    try:
        cluster = LocalCluster(n_workers=count, threads_per_worker=1, processes=True,
                               host='127.0.0.1', dashboard_address=None,
                               silence_logs=logging.ERROR, env=SINGLE_THREADED)
    except RuntimeError as error:
        raise ValueError(f'cannot start a local Dask cluster: {error}') from None
    return Client(cluster), cluster


def run_campaign(spec: CampaignSpec, out: Path, client, progress: CampaignProgress = None,
                 on_row: Optional[Callable[[dict], None]] = None) -> ResultsTable:
    """
    Fly the runs of ``spec`` not yet in ``out`` on ``client``; return the table.

    The table is rewritten every :data:`WRITE_INTERVAL` s (less often once a
    rewrite takes long) and at the end, also when interrupted (KeyboardInterrupt,
    re-raised after the write); ValueError when the cluster has lost every worker.
    ``on_row`` is called with each finished row.
    """
    from distributed import as_completed
    table = ResultsTable(out, spec)
    todo = [index for index in range(spec.n_runs) if index not in table.finished]
    progress = progress or CampaignProgress(None, spec.n_runs, spec.n_runs - len(todo))
    if not todo:
        return table
    context = client.scatter(make_context(spec), broadcast=True)
    spec_future = client.scatter(spec, broadcast=True)
    futures = client.map(fly_index, [context] * len(todo), [spec_future] * len(todo), todo,
                         pure=False)
    index_of = {future.key: index for future, index in zip(futures, todo)}
    completed = as_completed(futures)
    last_write = last_look = last_worker = time.monotonic()
    write_cost = 0.0
    try:
        while not completed.is_empty():
            batch = completed.next_batch(block=False)
            now = time.monotonic()
            if not batch:
                if now - last_look > WORKER_CHECK_INTERVAL:
                    last_look = now
                    if client.scheduler_info()['workers']:
                        last_worker = now
                    elif now - last_worker > NO_WORKERS_TIMEOUT:
                        raise ValueError(f'the Dask cluster has had no workers for '
                                         f'{NO_WORKERS_TIMEOUT:g} s; {len(table.rows)} runs kept')
                time.sleep(POLL_INTERVAL)
                continue
            last_worker = now
            for future in batch:
                try:
                    row = future.result()
                except Exception as error:  # noqa: B902 - a lost worker is one failed run
                    row = empty_row(spec.run(index_of[future.key]))
                    row.update(status=STATUS_ERROR, error=f'{type(error).__name__}: {error}')
                table.add(row)
                progress.update(row['status'])
                if on_row is not None:
                    on_row(row)
            # Rewriting the whole table costs more as it grows: at most ~5 % of the time.
            if now - last_write > max(WRITE_INTERVAL, 20.0 * write_cost):
                table.write()
                last_write = time.monotonic()
                write_cost = last_write - now
    finally:
        client.cancel(futures)
        table.write()
    return table


def _run(args: argparse.Namespace) -> int:
    spec = load_spec(args.spec)
    out = args.out if args.out is not None else Path('runs') / f'campaign_{spec.name}'
    table = ResultsTable(out, spec)  # checks a folder of another spec before any work
    if args.resume and not table.finished:
        raise ValueError(f'--resume: {out} holds no results of this spec yet')
    stream = {'auto': sys.stderr.isatty(), 'always': True, 'never': False}[args.progress]
    progress = CampaignProgress(sys.stderr if stream else None, spec.n_runs,
                                len(table.finished))
    print(f'{spec.name}: {spec.n_runs} runs ({len(spec.cells)} cells x {spec.runs_per_cell}), '
          f'{len(table.finished)} already in {out}/', flush=True)
    start = time.monotonic()
    client, cluster = _client(args.scheduler, args.workers)
    try:
        workers = len(client.scheduler_info()['workers'])
        try:
            table = run_campaign(spec, out, client, progress)
        except KeyboardInterrupt:
            print(f'\n{PROGRAM}: interrupted; {len(ResultsTable(out, spec).finished)} of '
                  f'{spec.n_runs} runs kept in {out}/ (rerun to resume)', file=sys.stderr)
            return INTERRUPTED
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    summary = summarise(table.rows.values())
    (out / SUMMARY_FILE).write_text(summary_markdown(summary, spec.name))
    if not args.no_plots:
        from .plots import plot_campaign
        plot_campaign(list(table.rows.values()),
                      [p.name for p in spec.perturbations if p.distribution != 'constant'], out)
    print(f'{spec.n_runs} runs ({progress.failed} failed this time) on {workers} worker(s) in '
          f'{time.monotonic() - start:.1f} s; wrote {out}/')
    print(summary_text(summary))
    return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the command line; return the exit code (0 ok, 2 bad input, 130 interrupted)."""
    args = _parser().parse_args(argv)
    return run_command(PROGRAM, lambda: _run(args))


if __name__ == '__main__':
    sys.exit(main())

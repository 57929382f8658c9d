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
The campaign's results: one Parquet table, a row per run, and its summary.

The table (``results.parquet``) is rewritten whole into a temporary file and
renamed over the old one, so it is always a complete table of the runs
finished so far (a rename is atomic); its schema metadata holds the spec's
fingerprint, so a rerun into the same folder resumes only the same campaign.

The summary gives per (scenario, plant) and contender the median, 95th
percentile and worst (nearest-rank statistics; a step that never settles
counts as infinitely slow) of the headline metrics, and the failure rate.
"""

import math
import os
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Sequence, Tuple

from auv_mpc_ros.campaign.runs import METRICS, STATUS_OK, TIMING_COLUMNS, TRACE_FIELDS
from auv_mpc_ros.campaign.spec import CampaignSpec
from auv_mpc_ros.core.autopilot import AXES
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

RESULTS_FILE = 'results.parquet'
SUMMARY_FILE = 'summary.md'
_FINGERPRINT_KEY = b'auv_mpc_campaign.fingerprint'

#: Headline metrics of the summary: column, label, unit.
SUMMARY_METRICS = (
    ('depth.settling_time', 'depth settling', 's'),
    ('depth.overshoot', 'depth overshoot', 'm'),
    ('depth.state_peak', 'peak pitch', 'rad'),
    ('depth.reversals', 'stern-plane reversals', ''),
    ('steering.settling_time', 'heading settling', 's'),
    ('steering.overshoot', 'heading overshoot', 'rad'),
    ('steering.reversals', 'rudder reversals', ''),
    ('speed.settling_time', 'speed settling', 's'),
)
#: Step metrics: where the run had a step (``<axis>.step_size``), a missing value means
#: "never" (the worst possible); an axis without a step has none.
_NEVER_IS_WORST = {'depth.settling_time', 'steering.settling_time', 'speed.settling_time'}


def schema(spec: CampaignSpec) -> pa.Schema:
    """Return the table's columns and types for ``spec`` (nullable metrics)."""
    fields = [pa.field('index', pa.int64()), pa.field('scenario', pa.string()),
              pa.field('plant', pa.string()), pa.field('contender', pa.string()),
              pa.field('replicate', pa.int64())]
    fields += [pa.field(f'p.{p.name}', pa.float64()) for p in spec.perturbations]
    fields += [pa.field('status', pa.string()), pa.field('error', pa.string())]
    fields += [pa.field(f'{axis}.{name}', pa.float64()) for axis in AXES for name in METRICS]
    fields += [pa.field('depth.max_depth', pa.float64())]
    fields += [pa.field(f'trace.{name}', pa.list_(pa.float64())) for name in TRACE_FIELDS]
    fields += [pa.field('wall_time', pa.float64()), pa.field('cpu_time', pa.float64()),
               pa.field('worker', pa.string())]
    return pa.schema(fields, metadata={_FINGERPRINT_KEY: spec.fingerprint.encode()})


def rows_to_table(rows: Iterable[Mapping[str, Any]], table_schema: pa.Schema) -> pa.Table:
    """Build the table of ``rows`` (sorted by run index; absent columns are null)."""
    ordered = sorted(rows, key=lambda row: row['index'])
    columns = {name: [row.get(name) for row in ordered] for name in table_schema.names}
    return pa.Table.from_pydict(columns, schema=table_schema)


class ResultsTable:
    """The runs finished so far, kept in ``folder/results.parquet``."""

    def __init__(self, folder: Path, spec: CampaignSpec):
        """
        Open (or start) the table of ``spec`` in ``folder``.

        ValueError when the folder holds the results of another spec.
        """
        self.folder = Path(folder)
        self.path = self.folder / RESULTS_FILE
        self.schema = schema(spec)
        self.rows: Dict[int, Dict[str, Any]] = {}
        if self.path.exists():
            try:
                table = pq.read_table(self.path)
            except (OSError, pa.ArrowException) as error:
                raise ValueError(f'{self.path}: not a readable results table: {error}') from None
            found = (table.schema.metadata or {}).get(_FINGERPRINT_KEY, b'').decode()
            if found != spec.fingerprint:
                raise ValueError(f'{self.path} holds another campaign (spec fingerprint '
                                 f'{found or "none"}, this spec {spec.fingerprint}); '
                                 'use another --out folder')
            self.rows = {row['index']: row for row in table.to_pylist()}

    @property
    def finished(self) -> set:
        """Return the indices of the runs in the table (whatever their status)."""
        return set(self.rows)

    def add(self, row: Mapping[str, Any]) -> None:
        """Add a finished run (kept in memory until :meth:`write`)."""
        self.rows[int(row['index'])] = dict(row)

    def write(self) -> None:
        """Write the whole table atomically (temporary file, then rename)."""
        self.folder.mkdir(parents=True, exist_ok=True)
        temporary = self.path.with_name(f'.{RESULTS_FILE}.{os.getpid()}.tmp')
        pq.write_table(rows_to_table(self.rows.values(), self.schema), temporary)
        os.replace(temporary, self.path)


def nearest_rank(values: Sequence[float], percent: float) -> float:
    """Return the nearest-rank ``percent`` percentile of ``values`` (inf allowed)."""
    ordered = sorted(values)
    rank = max(1, math.ceil(percent / 100.0 * len(ordered)))
    return ordered[rank - 1]


def _metric_values(rows: List[Mapping[str, Any]], column: str) -> List[float]:
    values = []
    for row in rows:
        value = row.get(column)
        if value is None:
            axis = column.split('.', 1)[0]
            if column in _NEVER_IS_WORST and row.get(f'{axis}.step_size') is not None:
                values.append(math.inf)
            continue
        values.append(float(value))
    return values


def summarise(rows: Iterable[Mapping[str, Any]]) -> Dict[Tuple[str, str], Dict[str, Dict]]:
    """
    Return {(scenario, plant): {contender: statistics}} of the finished runs.

    Statistics: ``runs``, ``failed`` (fraction not ``ok``) and per
    :data:`SUMMARY_METRICS` column (median, p95, worst) over the ok runs, or
    None when no ok run has it; for settling times also ``<column>.never``,
    the fraction of the ok runs whose step never settled.
    """
    groups: Dict[Tuple[str, str], Dict[str, List]] = {}
    for row in rows:
        groups.setdefault((row['scenario'], row['plant']), {}).setdefault(
            row['contender'], []).append(row)
    summary = {}
    for cell, contenders in groups.items():
        summary[cell] = {}
        for contender, runs in contenders.items():
            ok = [row for row in runs if row['status'] == STATUS_OK]
            stats: Dict[str, Any] = {'runs': len(runs), 'failed': 1.0 - len(ok) / len(runs)}
            for column, _, _ in SUMMARY_METRICS:
                values = _metric_values(ok, column)
                stats[column] = (nearest_rank(values, 50.0), nearest_rank(values, 95.0),
                                 max(values)) if values else None
                if column in _NEVER_IS_WORST and values:
                    stats[f'{column}.never'] = sum(map(math.isinf, values)) / len(values)
            summary[cell][contender] = stats
    return summary


def _number(value: float) -> str:
    if math.isinf(value):
        return 'never'
    return f'{value:.3g}'


def _table_rows(stats: Mapping[str, Mapping[str, Any]]) -> Tuple[List[str], List[List[str]]]:
    contenders = list(stats)
    header = ['metric (median / p95 / worst)'] + contenders
    lines = [['runs'] + [str(stats[c]['runs']) for c in contenders],
             ['failure rate'] + [f'{100.0 * stats[c]["failed"]:.1f} %' for c in contenders]]
    for column, label, unit in SUMMARY_METRICS:
        cells = []
        for contender in contenders:
            value = stats[contender][column]
            cell = '-' if value is None else ' / '.join(_number(v) for v in value)
            never = stats[contender].get(f'{column}.never')
            if never:
                cell += f' ({100.0 * never:.1f} % never)'
            cells.append(cell)
        lines.append([f'{label} ({unit})' if unit else label] + cells)
    return header, lines


def summary_text(summary: Mapping[Tuple[str, str], Mapping[str, Mapping]]) -> str:
    """Render the summary as aligned plain-text tables, one per (scenario, plant)."""
    blocks = []
    for (scenario, plant), stats in summary.items():
        header, lines = _table_rows(stats)
        widths = [max(len(row[i]) for row in [header] + lines) for i in range(len(header))]
        text = [f'{scenario} on {plant}',
                '  '.join(cell.ljust(w) for cell, w in zip(header, widths)),
                '  '.join('-' * w for w in widths)]
        text += ['  '.join(cell.ljust(w) for cell, w in zip(row, widths)) for row in lines]
        blocks.append('\n'.join(text))
    return '\n\n'.join(blocks)


def summary_markdown(summary: Mapping[Tuple[str, str], Mapping[str, Mapping]],
                     title: str) -> str:
    """Render the summary as Markdown (``summary.md``)."""
    parts = [f'# Campaign {title}', '',
             'Median / 95th percentile / worst over the runs that finished (nearest rank; '
             '"never": a step that did not settle).', '']
    for (scenario, plant), stats in summary.items():
        header, lines = _table_rows(stats)
        parts += [f'## {scenario} on {plant}', '', '| ' + ' | '.join(header) + ' |',
                  '|' + '---|' * len(header)]
        parts += ['| ' + ' | '.join(row) + ' |' for row in lines]
        parts.append('')
    return '\n'.join(parts)


def ok_array(rows: Iterable[Mapping[str, Any]], column: str) -> np.ndarray:
    """Return ``column`` over the ok runs as floats (NaN where missing)."""
    return np.array([np.nan if row.get(column) is None else float(row[column])
                     for row in rows if row['status'] == STATUS_OK])


def comparable(table: pa.Table) -> pa.Table:
    """Return ``table`` without the machine-dependent columns (for run-by-run equality)."""
    return table.drop_columns([name for name in TIMING_COLUMNS if name in table.column_names])

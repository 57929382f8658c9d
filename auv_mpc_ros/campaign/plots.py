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
Campaign figures: percentile bands of the trajectories, metric histograms, sensitivities.

``bands_<scenario>_<plant>.png``: per contender the median and the 5-95 %
band of depth, pitch, heading and speed over time; ``histograms.png``: per
headline metric, one histogram per contender; ``sensitivity.png``: the depth
settling time and the peak pitch of every ok run against each perturbation.
"""

from pathlib import Path
from typing import Any, Dict, List, Mapping, Sequence

from auv_mpc_ros.campaign.results import ok_array, SUMMARY_METRICS
from auv_mpc_ros.campaign.runs import STATUS_OK, TRACE_PERIOD
import numpy as np

#: Trace panels: name, label.
_PANELS = (('depth', 'depth (m)'), ('pitch', 'pitch (rad)'), ('heading', 'heading (rad)'),
           ('speed', 'surge speed (m/s)'))
#: Metrics plotted against each perturbation.
_SENSITIVITY = (('depth.settling_time', 'depth settling (s)'),
                ('depth.state_peak', 'peak pitch (rad)'))


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as pyplot
    return pyplot


def _by_contender(rows: Sequence[Mapping[str, Any]]) -> Dict[str, List[Mapping[str, Any]]]:
    groups: Dict[str, List[Mapping[str, Any]]] = {}
    for row in rows:
        groups.setdefault(row['contender'], []).append(row)
    return groups


def _legend_handles(groups: Mapping[str, Any]) -> list:
    from matplotlib.patches import Patch
    return [Patch(color=f'C{colour}', label=name) for colour, name in enumerate(groups)]


def plot_bands(rows: Sequence[Mapping[str, Any]], path: Path, title: str) -> None:
    """Draw the 5-95 % bands and medians of the traces of one (scenario, plant)."""
    pyplot = _pyplot()
    figure, axes = pyplot.subplots(len(_PANELS), 1, figsize=(9, 10), sharex=True)
    for colour, (contender, runs) in enumerate(_by_contender(rows).items()):
        ok = [row for row in runs if row['status'] == STATUS_OK and row.get('trace.depth')]
        if not ok:
            continue
        for axis, (name, label) in zip(axes, _PANELS):
            traces = np.array([row[f'trace.{name}'] for row in ok])
            time = TRACE_PERIOD * np.arange(traces.shape[1])
            low, median, high = np.percentile(traces, [5.0, 50.0, 95.0], axis=0)
            axis.fill_between(time, low, high, color=f'C{colour}', alpha=0.25, linewidth=0)
            axis.plot(time, median, color=f'C{colour}', label=f'{contender} ({len(ok)} runs)')
            axis.set_ylabel(label)
    axes[0].invert_yaxis()  # depth positive down
    axes[0].legend(loc='best', fontsize='small')
    axes[0].set_title(f'{title}: median and 5-95 % band')
    axes[-1].set_xlabel('time (s)')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    pyplot.close(figure)


def plot_histograms(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Draw one histogram per headline metric and contender (ok runs, finite values)."""
    pyplot = _pyplot()
    columns = 2
    lines = (len(SUMMARY_METRICS) + columns - 1) // columns
    figure, axes = pyplot.subplots(lines, columns, figsize=(10, 2.6 * lines))
    groups = _by_contender(rows)
    for axis, (column, label, unit) in zip(axes.flat, SUMMARY_METRICS):
        for colour, (contender, runs) in enumerate(groups.items()):
            values = ok_array(runs, column)
            values = values[np.isfinite(values)]
            if values.size:
                axis.hist(values, bins=30, histtype='step', color=f'C{colour}', label=contender)
        axis.set_xlabel(f'{label} ({unit})' if unit else label)
        axis.set_ylabel('runs')
    figure.legend(handles=_legend_handles(groups), loc='upper right', fontsize='small')
    for axis in list(axes.flat)[len(SUMMARY_METRICS):]:
        axis.set_visible(False)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    pyplot.close(figure)


def plot_sensitivity(rows: Sequence[Mapping[str, Any]], perturbations: Sequence[str],
                     path: Path) -> None:
    """Draw the sensitivity metrics of every ok run against each perturbation."""
    pyplot = _pyplot()
    if not perturbations:
        return
    figure, axes = pyplot.subplots(len(perturbations), len(_SENSITIVITY), squeeze=False,
                                   figsize=(10, 2.6 * len(perturbations)))
    groups = _by_contender(rows)
    for line, name in enumerate(perturbations):
        for column, (metric, label) in enumerate(_SENSITIVITY):
            axis = axes[line, column]
            for colour, (contender, runs) in enumerate(groups.items()):
                axis.scatter(ok_array(runs, f'p.{name}'), ok_array(runs, metric), s=6,
                             color=f'C{colour}', label=contender, alpha=0.6)
            axis.set_xlabel(name)
            axis.set_ylabel(label)
    figure.legend(handles=_legend_handles(groups), loc='upper right', fontsize='small')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    pyplot.close(figure)


def plot_campaign(rows: Sequence[Mapping[str, Any]], perturbations: Sequence[str],
                  folder: Path) -> List[Path]:
    """Draw every campaign figure into ``folder``; return the files written."""
    written = []
    cells: Dict[tuple, List[Mapping[str, Any]]] = {}
    for row in rows:
        cells.setdefault((row['scenario'], row['plant']), []).append(row)
    for (scenario, plant), cell_rows in cells.items():
        path = Path(folder) / f'bands_{scenario}_{plant}.png'
        plot_bands(cell_rows, path, f'{scenario} on {plant}')
        written.append(path)
    plot_histograms(rows, Path(folder) / 'histograms.png')
    written.append(Path(folder) / 'histograms.png')
    if perturbations:
        plot_sensitivity(rows, perturbations, Path(folder) / 'sensitivity.png')
        written.append(Path(folder) / 'sensitivity.png')
    return written

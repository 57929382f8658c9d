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
Trajectory writers: a CSV of every logged column and one PNG per axis.

The figures follow the paper's (Figures 2-5): the output against its set
point over time, with the command below it; the depth figure adds the pitch
angle with its limit.  Rendering uses matplotlib's Agg canvas through the
object API (no pyplot, no display, no global state).
"""

import os
from pathlib import Path
from typing import Dict, Mapping, Optional

import numpy as np

from .autopilot import AXES, AXIS_SPECS, COMMAND_FIELDS, SETPOINT_FIELDS
from .frames import wrap_angle
from .metrics import AxisLimits
from .simulation import Trajectory
from .vehicle import STATE_FIELDS

#: Title, output label and command label of each axis' figure.
_FIGURE_TEXT = {
    'speed': ('Speed control', 'surge speed u (m/s)', 'thrust (N)'),
    'steering': ('Heading control', 'heading (rad)', 'rudder (deg)'),
    'depth': ('Depth control', 'depth (m)', 'stern plane (deg)'),
}

#: Scale from the command's unit to the plotted one.
_COMMAND_SCALE = {'speed': 1.0, 'steering': float(np.degrees(1.0)),
                  'depth': float(np.degrees(1.0))}


def csv_header() -> list:
    """Column names of :func:`write_csv`, in order."""
    return (['time']
            + list(STATE_FIELDS)
            + [f'measured_{name}' for name in STATE_FIELDS]
            + [f'setpoint_{SETPOINT_FIELDS[axis]}' for axis in AXES]
            + [f'command_{COMMAND_FIELDS[axis]}' for axis in AXES]
            + [f'{log}_{axis}' for log in ('status', 'solve_time', 'active_constraints',
                                           'slack') for axis in AXES])


def write_csv(trajectory: Trajectory, path: os.PathLike) -> Path:
    """
    Write every logged column of ``trajectory`` to ``path`` (one row per control instant).

    SI units (s, m, rad, m/s, rad/s, N); columns as :func:`csv_header`.
    """
    path = Path(path)
    table = np.column_stack([
        trajectory.time, trajectory.state, trajectory.measured, trajectory.setpoints,
        trajectory.commands, trajectory.status, trajectory.solve_time,
        trajectory.active_constraints, trajectory.slack])
    np.savetxt(path, table, delimiter=',', header=','.join(csv_header()), comments='',
               fmt='%.10g')
    return path


def _displayed_output(trajectory: Trajectory, axis: str) -> np.ndarray:
    output = trajectory.output(axis)
    if AXIS_SPECS[axis].wrap_output:
        setpoint = trajectory.setpoint(axis)
        return setpoint - wrap_angle(setpoint - output)
    return output


def plot_axis(trajectory: Trajectory, axis: str, path: os.PathLike,
              limits: Optional[AxisLimits] = None) -> Path:
    """
    Render the figure of ``axis`` to a PNG at ``path``.

    Top: output and set point against time; depth adds pitch (deg) with its
    limit; bottom: the command, with dashed input limits if ``limits`` is given.
    """
    if axis not in _FIGURE_TEXT:
        raise ValueError(f'unknown axis {axis!r}; expected one of {AXES}')
    # Imported here: matplotlib is a third of the start-up of a run that draws nothing.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    title, output_label, command_label = _FIGURE_TEXT[axis]
    with_pitch = limits is not None and limits.state_field is not None
    figure = Figure(figsize=(7.0, 6.5 if with_pitch else 5.0), layout='constrained')
    FigureCanvasAgg(figure)
    panels = figure.subplots(3 if with_pitch else 2, 1, sharex=True)
    time = trajectory.time
    top = panels[0]
    top.plot(time, trajectory.setpoint(axis), 'r--', linewidth=1.2, label='set point')
    top.plot(time, _displayed_output(trajectory, axis), 'b-', linewidth=1.5, label='output')
    top.set_ylabel(output_label)
    top.legend(loc='best')
    scenario = trajectory.scenario
    paper = f' (paper {scenario.figure})' if scenario.figure else ''
    top.set_title(f'{title}: {scenario.name} on {trajectory.plant_name}{paper}')
    if with_pitch:
        middle = panels[1]
        middle.plot(time, np.degrees(trajectory.field(limits.state_field)), 'b-',
                    linewidth=1.2)
        bound = float(np.degrees(limits.state_max))
        for level in (-bound, bound):
            middle.axhline(level, color='k', linestyle=':', linewidth=1.0)
        middle.set_ylabel(f'{limits.state_field} (deg)')
    bottom = panels[-1]
    scale = _COMMAND_SCALE[axis]
    bottom.step(time, trajectory.command(axis) * scale, 'b-', where='post', linewidth=1.2)
    if limits is not None:
        for level in (limits.input_min, limits.input_max):
            bottom.axhline(level * scale, color='k', linestyle=':', linewidth=1.0)
    bottom.set_ylabel(command_label)
    bottom.set_xlabel('time (s)')
    for panel in panels:
        panel.grid(True, alpha=0.4)
    path = Path(path)
    figure.savefig(path, dpi=100)
    return path


def plot_trajectory(trajectory: Trajectory, directory: os.PathLike,
                    limits: Optional[Mapping[str, AxisLimits]] = None,
                    prefix: str = '') -> Dict[str, Path]:
    """
    Write ``<prefix><axis>.png`` for every axis into ``directory``; return the paths by axis.

    :param limits: AxisLimits per axis, drawn on the figures when given.
    """
    directory = Path(directory)
    return {axis: plot_axis(trajectory, axis, directory / f'{prefix}{axis}.png',
                            None if limits is None else limits[axis])
            for axis in AXES}

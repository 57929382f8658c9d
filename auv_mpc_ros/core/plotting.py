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
object API (no pyplot, no display, no global state).  Missions add the XY
track map and the depth profile along the track.
"""

import math
import os
from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple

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


def _figure(size: Tuple[float, float]):
    """Return a matplotlib Figure of ``size`` (inches) on an Agg canvas."""
    # Imported here: matplotlib is a third of the start-up of a run that draws nothing.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    figure = Figure(figsize=size, layout='constrained')
    FigureCanvasAgg(figure)
    return figure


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
    title, output_label, command_label = _FIGURE_TEXT[axis]
    with_pitch = limits is not None and limits.state_field is not None
    figure = _figure((7.0, 6.5 if with_pitch else 5.0))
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


def plot_track(trajectory: Trajectory, waypoints: Sequence[Tuple[float, float]],
               path: os.PathLike, current: Tuple[float, float] = (0.0, 0.0),
               title: str = '') -> Path:
    """
    Render the XY map of a mission to a PNG: path, waypoints, track and current.

    East (m) to the right, north (m) up, equal scales.

    :param waypoints: (north, east) of each waypoint flown, in order (m).
    :param current: the current (north, east) in m/s, drawn as an arrow when non-zero.
    """
    figure = _figure((7.0, 7.0))
    axes = figure.subplots()
    north, east = np.array(waypoints, dtype=float).T
    axes.plot(east, north, 'r--', linewidth=1.0, label='path')
    axes.plot(east, north, 'ko', markersize=4, label='waypoints')
    for index, (n, e) in enumerate(zip(north, east)):
        axes.annotate(str(index), (e, n), textcoords='offset points', xytext=(4, 4),
                      fontsize=8)
    axes.plot(trajectory.field('east'), trajectory.field('north'), 'b-', linewidth=1.2,
              label='track')
    speed = float(np.hypot(*current))
    if speed > 0.0:  # in the lower left corner, in axes coordinates (the map is to scale)
        tail = np.array([0.08, 0.08])
        head = tail + 0.1 * np.array([current[1], current[0]]) / speed
        axes.annotate('', xy=tuple(head), xytext=tuple(tail), xycoords='axes fraction',
                      arrowprops={'arrowstyle': '->', 'color': 'g', 'linewidth': 2.0})
        axes.text(0.03, 0.02, f'current {speed:.2f} m/s', color='g', fontsize=9,
                  transform=axes.transAxes)
    axes.set_aspect('equal', adjustable='datalim')
    axes.set_xlabel('east (m)')
    axes.set_ylabel('north (m)')
    axes.set_title(title or f'{trajectory.scenario.name} on {trajectory.plant_name}')
    axes.legend(loc='best')
    axes.grid(True, alpha=0.4)
    path = Path(path)
    figure.savefig(path, dpi=100)
    return path


def plot_depth_profile(trajectory: Trajectory, path: os.PathLike,
                       pitch_limit: Optional[float] = None, title: str = '') -> Path:
    """
    Render depth and pitch against the distance travelled over ground (m) to a PNG.

    Top: depth and its set point (m, down); bottom: pitch (deg) with the limit if given (rad).
    """
    figure = _figure((7.0, 5.5))
    top, bottom = figure.subplots(2, 1, sharex=True)
    travelled = np.concatenate([[0.0], np.cumsum(np.hypot(
        np.diff(trajectory.field('north')), np.diff(trajectory.field('east'))))])
    top.plot(travelled, trajectory.setpoint('depth'), 'r--', linewidth=1.2, label='set point')
    top.plot(travelled, trajectory.field('down'), 'b-', linewidth=1.5, label='depth')
    top.invert_yaxis()
    top.set_ylabel('depth (m)')
    top.legend(loc='best')
    top.set_title(title or f'Depth along track: {trajectory.scenario.name} on '
                  f'{trajectory.plant_name}')
    bottom.plot(travelled, np.degrees(trajectory.field('pitch')), 'b-', linewidth=1.2)
    if pitch_limit is not None:
        for level in (-pitch_limit, pitch_limit):
            bottom.axhline(math.degrees(level), color='k', linestyle=':', linewidth=1.0)
    bottom.set_ylabel('pitch (deg)')
    bottom.set_xlabel('distance along track (m)')
    for panel in (top, bottom):
        panel.grid(True, alpha=0.4)
    path = Path(path)
    figure.savefig(path, dpi=100)
    return path

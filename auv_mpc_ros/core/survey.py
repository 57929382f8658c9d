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
Fly a mission headless: the guidance on top of the closed loop, at the control period.

The guidance steps once per control instant on the state the autopilot sees,
and its set points are flown from the next instant on (the start set points
at the first instant): the order in which the ROS guidance node and the
controllers meet in lockstep, so a headless mission equals the ROS run bit
for bit.
"""

from dataclasses import astuple, dataclass
import math
import os
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .autopilot import Autopilot, node_name
from .config import load_params
from .guidance import (build_legs, cross_current, GuidanceOutput, GuidanceSettings, Leg, LosLaw,
                       path_angle, Waypoint)
from .guide import Guide, make_guide
from .leg_metrics import leg_metrics, LegMetrics, line_summary
from .metrics import params_limits, run_report, trajectory_metrics
from .mission import Mission
from .plotting import plot_depth_profile, plot_track, plot_trajectory, write_csv
from .run_files import write_json
from .scenarios import AxisSchedule, Scenario, Schedule
from .simulation import build_closed_loop, plant_current, simulate, Trajectory
from .vehicle import Setpoints, STATE_FIELDS, VehicleState

#: Seconds added to a mission's estimated duration (turns, depth changes).
DURATION_MARGIN = 30.0


class GuidedSetpoints:
    """
    The set-point source :func:`simulate` takes for a mission (its ``guidance``).

    Call k steps the guide on the seen state of instant k and returns the set
    points it computed at k - 1; at k = 0 the start set points (those the
    launcher's mission node publishes before the first instant).  ``outputs``
    logs each step's :class:`GuidanceOutput` (the progress at instant k).

    :param guide: the guide, with its path.
    :param start: the set points of instant 0 (see :func:`start_setpoints`).
    """

    def __init__(self, guide: Guide, start: Setpoints):
        """Wrap ``guide``, which must already have its path."""
        if not guide.has_path:
            raise ValueError('the guide has no path to fly')
        self.guide = guide
        self.outputs: List[GuidanceOutput] = []
        self._held = start

    def __call__(self, k: int, seen: VehicleState) -> Setpoints:
        """Return the set points flown at instant ``k`` (see the class docstring)."""
        output = self.guide.step(seen.north, seen.east, seen.down)
        self.outputs.append(output)
        flown, self._held = self._held, output.setpoints
        return flown


def start_setpoints(mission: Mission, settings: GuidanceSettings) -> Setpoints:
    """
    Return where a headless mission starts the vehicle: speed, heading and depth.

    At the origin (the plant starts at north = east = 0), at the first
    waypoint's depth and speed, heading along the first leg flown (the run-in
    leg to the first waypoint when that is further than ``switch_distance``).
    """
    first = mission.waypoints[0]
    origin = Waypoint(0.0, 0.0, first.depth, first.speed)
    far = math.hypot(first.north, first.east) > max(settings.switch_distance, 1.0)
    target = first if far else mission.waypoints[1]
    return Setpoints(first.speed, path_angle(origin, target), first.depth)


def estimated_duration(legs: Tuple[Leg, ...], current: Tuple[float, float],
                       period: float) -> float:
    """
    Return the time (s, whole periods) to fly ``legs`` in a current (north, east m/s).

    Each leg at its speed, crabbed against the current across it, plus
    :data:`DURATION_MARGIN`.  ValueError when a leg cannot be flown against the current.
    """
    total = DURATION_MARGIN
    for leg in legs:
        across = cross_current(*current, leg.angle)
        along = math.cos(leg.angle) * current[0] + math.sin(leg.angle) * current[1]
        ground = math.sqrt(max(leg.speed ** 2 - across ** 2, 0.0)) + along
        if not ground > 0.0:
            raise ValueError(f'a leg at {leg.speed} m/s cannot make way against the current')
        total += leg.length / ground
    return math.ceil(total / period) * period


@dataclass(frozen=True)
class MissionRun:
    """
    A flown mission: the closed-loop trajectory and the guidance log.

    ``legs`` are the legs flown (``run_in`` = 1 when a run-in leg to the first
    waypoint comes first); ``leg_index`` (``len(legs)`` once complete),
    ``along_track``, ``cross_track`` (m, measured position) and ``crab`` (rad)
    are the guidance's progress at each instant; ``current`` the plant's
    current (north, east m/s).
    """

    mission: Mission
    trajectory: Trajectory
    law: LosLaw
    legs: Tuple[Leg, ...]
    run_in: int
    leg_index: np.ndarray
    along_track: np.ndarray
    cross_track: np.ndarray
    crab: np.ndarray
    complete: bool
    current: Tuple[float, float]

    @classmethod
    def from_outputs(cls, mission: Mission, trajectory: Trajectory, guide: Guide,
                     outputs: Sequence[GuidanceOutput],
                     current: Tuple[float, float]) -> 'MissionRun':
        """Assemble a run from the guide that flew it and its output at each instant."""
        legs = guide.follower.legs
        return cls(
            mission=mission, trajectory=trajectory, law=guide.settings.law, legs=legs,
            run_in=guide.run_in,
            leg_index=np.array([len(legs) if o.complete else o.leg for o in outputs]),
            along_track=np.array([o.along_track for o in outputs]),
            cross_track=np.array([o.cross_track for o in outputs]),
            crab=np.array([o.crab for o in outputs]), complete=outputs[-1].complete,
            current=current)

    def leg_metrics(self) -> List[LegMetrics]:
        """Return the per-leg metrics (true position; see :mod:`.leg_metrics`)."""
        trajectory = self.trajectory
        return leg_metrics(trajectory.time, trajectory.field('north'), trajectory.field('east'),
                           trajectory.field('yaw'), self.leg_index, self.legs,
                           self.mission.lines, self.run_in)

    def report(self) -> Dict[str, Any]:
        """Return the mission part of metrics.json: the law, the legs and the lines' worst."""
        metrics = self.leg_metrics()
        return {'mission': self.mission.name, 'law': self.law.value, 'complete': self.complete,
                'current': list(self.current), 'lines': line_summary(metrics),
                'legs': [m.to_dict() for m in metrics]}


def mission_scenario(mission: Mission, start: Setpoints, duration: float) -> Scenario:
    """Return the Scenario a mission run is logged under (its start; set points from the guide)."""
    return Scenario(name=mission.name, duration=duration, initial=start,
                    schedule=Schedule(*map(AxisSchedule.constant, astuple(start))),
                    description=mission.description or f'mission {mission.name}')


def run_mission(mission: Mission, plant_name: Optional[str] = None,
                params: Optional[Mapping[str, Mapping[str, Any]]] = None,
                law: Optional[LosLaw] = None, duration: Optional[float] = None,
                seed: Optional[int] = None,
                progress: Optional[Callable[[int, int], None]] = None,
                through_odometry: bool = False,
                build_autopilot: Callable[[Mapping], Autopilot] = Autopilot.from_params
                ) -> MissionRun:
    """
    Fly ``mission`` headless on a fresh closed loop and log the guidance.

    :param mission: the path.
    :param plant_name: ``linear`` or ``remus100``; default ``plant_simulator.plant``.
    :param params: params-file contents (default: the shipped file).
    :param law: overrides ``guidance.law`` (e.g. plain LOS for a comparison).
    :param duration: run length (s); default :func:`estimated_duration`.
    :param seed: sensor-noise seed instead of ``plant_simulator.seed``.
    :param progress: passed to :func:`~auv_mpc_ros.core.simulation.simulate`,
        as is ``through_odometry``.
    :param build_autopilot: passed to :func:`~auv_mpc_ros.core.simulation.build_closed_loop`.
    """
    params = load_params() if params is None else params
    guide = make_guide(params, law)
    guide.set_path(mission.waypoints)
    plant, autopilot, plant_name = build_closed_loop(params, plant_name, seed,
                                                     build_autopilot=build_autopilot)
    current = horizontal(plant_current(plant))
    if duration is None:
        duration = estimated_duration(build_legs(mission.waypoints, guide.settings.dive_angle),
                                      current, autopilot.control_period)
    start = start_setpoints(mission, guide.settings)
    source = GuidedSetpoints(guide, start)
    trajectory = simulate(plant, autopilot, mission_scenario(mission, start, duration),
                          plant_name=plant_name, progress=progress,
                          through_odometry=through_odometry, guidance=source)
    return MissionRun.from_outputs(mission, trajectory, guide, source.outputs, current)


def replay_mission(mission: Mission, trajectory: Trajectory,
                   params: Mapping[str, Mapping[str, Any]], current: Tuple[float, float],
                   law: Optional[LosLaw] = None) -> MissionRun:
    """
    Rebuild the guidance log of a flown mission by stepping a fresh guide on its measured states.

    The guide is deterministic, so this is the log of the guide that flew it
    (a ROS run's guidance node, bit for bit in lockstep).
    """
    guide = make_guide(params, law)
    guide.set_path(mission.waypoints)
    measured = trajectory.measured
    columns = [STATE_FIELDS.index(name) for name in ('north', 'east', 'down')]
    outputs = [guide.step(*row) for row in measured[:, columns].tolist()]
    return MissionRun.from_outputs(mission, trajectory, guide, outputs, current)


def horizontal(current: np.ndarray) -> Tuple[float, float]:
    """Return the horizontal part (north, east m/s) of a NED current (m/s)."""
    return float(current[0]), float(current[1])


def legs_table(report: Mapping[str, Any]) -> str:
    """Format the per-leg figures of :meth:`MissionRun.report` as a text table."""
    def cell(value, digits=2):
        return '-' if value is None else f'{value:.{digits}f}'

    lines = [f'mission {report["mission"]} ({report["law"]}): '
             + ('complete' if report['complete'] else 'NOT complete'),
             f'{"leg":>4} {"kind":8} {"time s":>8} {"path m":>8} {"xte rms":>8} '
             f'{"xte max":>8} {"overshoot":>9} {"turn deg":>8}']
    for leg in report['legs']:
        kind = 'run-in' if leg['leg'] < 0 else 'line' if leg['line'] else 'transit'
        turn = None if leg['turn'] is None else math.degrees(leg['turn'])
        lines.append(f'{leg["leg"]:>4} {kind:8} {cell(leg["time"], 1):>8} '
                     f'{cell(leg["path_length"], 1):>8} {cell(leg["cross_track_rms"]):>8} '
                     f'{cell(leg["cross_track_max"]):>8} {cell(leg["overshoot"]):>9} '
                     f'{cell(turn, 0):>8}' + ('  LOOP' if leg['loop'] else ''))
    return '\n'.join(lines)


def write_guidance_csv(run: MissionRun, path: os.PathLike) -> Path:
    """Write the guidance log (time s, leg, along-track m, cross-track m, crab rad) as CSV."""
    path = Path(path)
    table = np.column_stack([run.trajectory.time, run.leg_index, run.along_track,
                             run.cross_track, run.crab])
    np.savetxt(path, table, delimiter=',', header='time,leg,along_track,cross_track,crab',
               comments='', fmt='%.10g')
    return path


def write_survey_files(run: MissionRun, out: os.PathLike,
                       params: Mapping[str, Mapping[str, Any]]) -> Dict[str, Any]:
    """
    Write a mission's own files into ``out``; return its report (:meth:`MissionRun.report`).

    ``guidance.csv``, ``track.png`` (XY map: path, waypoints, track, current) and
    ``depth_profile.png`` (depth and pitch along the track).
    """
    out = Path(out)
    trajectory = run.trajectory
    write_guidance_csv(run, out / 'guidance.csv')
    waypoints = [(leg.start.north, leg.start.east) for leg in run.legs] + [
        (run.legs[-1].end.north, run.legs[-1].end.east)]
    plot_track(trajectory, waypoints, out / 'track.png', run.current,
               f'{run.mission.name} ({run.law.value}) on {trajectory.plant_name}')
    plot_depth_profile(trajectory, out / 'depth_profile.png',
                       params[node_name('depth')]['limits.pitch_max'])
    return run.report()


def write_mission(run: MissionRun, out: os.PathLike, params: Mapping[str, Mapping[str, Any]],
                  plots: bool = True) -> Dict[str, Any]:
    """
    Write a flown mission into ``out``: CSVs, PNGs and metrics.json; return the report.

    ``trajectory.csv`` and the axis figures as for a scenario, the files of
    :func:`write_survey_files` (``guidance.csv`` alone without ``plots``);
    ``metrics.json`` is the scenario report of
    :func:`~auv_mpc_ros.core.metrics.run_report` plus ``mission`` (per-leg figures).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    trajectory = run.trajectory
    limits = params_limits(params)
    write_csv(trajectory, out / 'trajectory.csv')
    if plots:
        plot_trajectory(trajectory, out, limits)
        mission = write_survey_files(run, out, params)
    else:
        write_guidance_csv(run, out / 'guidance.csv')
        mission = run.report()
    report = run_report(trajectory, trajectory_metrics(trajectory, limits))
    report['mission'] = mission
    write_json(out / 'metrics.json', report)
    return report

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
One launcher run: its scenario and length, the status line, the files it writes.

Shared by the in-process (:mod:`~auv_mpc_ros.launcher.composition`) and the
multi-process (:mod:`~auv_mpc_ros.launcher.processes`) modes.
"""

import argparse
import gc
import math
from pathlib import Path
import sys
import time
from typing import Mapping, Optional

from auv_mpc_ros.bag import BagRecorder
from auv_mpc_ros.core.autopilot import AXES, node_name
from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.metrics import metrics_table, params_limits, run_report, \
    trajectory_metrics
from auv_mpc_ros.core.plants import params_current
from auv_mpc_ros.core.plotting import plot_trajectory, write_csv
from auv_mpc_ros.core.run_files import check_writable, write_json
from auv_mpc_ros.core.scenarios import load_scenario, Scenario, SETPOINT_NAMES
from auv_mpc_ros.core.setpoint_range import check_setpoints
from auv_mpc_ros.core.simulation import control_steps
from auv_mpc_ros.core.vehicle import Setpoints
from auv_mpc_ros.launcher.mission import held_scenario, Mission, status_line
from auv_mpc_ros.launcher.survey import Survey
from auv_mpc_ros.nodes.node_process import spin_until
from auv_mpc_ros.nodes.param_schema import PLANT_NODE
from auv_mpc_ros.nodes.plant_simulator import PlantSimulator
from auv_mpc_ros.nodes.qos import checked_namespace
import numpy as np
import rclpy
from rclpy.executors import Executor

#: Seconds between two status lines.
STATUS_PERIOD = 1.0
#: Most log rows preallocated (a longer run grows its log as it goes).
PREALLOCATED_ROWS = 65536
#: Wall seconds the mission and the bag recorder get to catch up after the run.
DRAIN_TIMEOUT = 5.0


def mission_scenario(args: argparse.Namespace, params: Mapping, plant: str) -> Scenario:
    """
    Return the ``--scenario`` or the held set points (unset ones hold the start).

    An open-ended run (held set points, no ``--duration``) gets a one-period
    scenario: the log records the duration actually flown.
    """
    if args.scenario is not None:
        return load_scenario(args.scenario, plant)
    start = Setpoints(**{name: float(params[PLANT_NODE][f'initial.{name}'])
                         for name in SETPOINT_NAMES})
    held = Setpoints(**{name: getattr(start, name) if getattr(args, name) is None
                        else getattr(args, name) for name in SETPOINT_NAMES})
    period = params[node_name(AXES[0])]['control_period']
    return held_scenario(start, held, args.duration or period)


class Run:
    """
    Shared state of one launcher run (either mode).

    :param args: the parsed command line (:func:`auv_mpc_ros.launcher.cli.parse_args`).
    :param params_file: the ROS 2 params file every node loads.
    """

    def __init__(self, args: argparse.Namespace, params_file: Path):
        """
        Check the arguments, read the params file, settle the scenario and its instants.

        Raises ValueError or OSError saying what is wrong (a bad namespace, a set
        point outside the controllers' ``setpoint.min/max``, an ``--out`` that
        cannot be written), before anything runs.
        """
        self.args = args
        args.namespace = checked_namespace(args.namespace)
        if args.out is not None:
            check_writable(args.out)
        if args.bag is not None and args.bag.exists() and any(args.bag.iterdir()):
            raise ValueError(f'--bag {args.bag}: already exists; give a new folder')
        self.params_file = params_file
        self.params = load_params(params_file, args.namespace)
        self.plant = args.plant or self.params[PLANT_NODE]['plant']
        self.survey = None if args.mission is None else Survey.load(
            args.mission, self.params, self.plant, args.duration)
        self.scenario = mission_scenario(args, self.params, self.plant) \
            if self.survey is None else self.survey.scenario
        check_setpoints({name: self.scenario.schedule.axis(name).values
                         for name in SETPOINT_NAMES}, self.params,
                        f'--scenario {args.scenario}' if args.scenario else 'held set point')
        self.period = self.params[node_name(AXES[0])]['control_period']
        open_ended = args.duration is None and args.scenario is None and self.survey is None
        duration = args.duration if args.duration is not None else self.scenario.duration
        self.steps = None if open_ended else control_steps(duration, self.period)
        self.duration = math.inf if open_ended else duration
        self.stop_requested = False
        self._next_status = 0.0

    @property
    def capacity(self) -> int:
        """Rows to preallocate for the log (an open-ended run grows it)."""
        return min(self.steps or 1024, PREALLOCATED_ROWS) + 1

    def recorder(self, context) -> Optional[BagRecorder]:
        """Return the ``--bag`` recorder node (None without ``--bag``)."""
        if self.args.bag is None:
            return None
        return BagRecorder(self.args.bag, self.args.namespace, self.args.sim_time,
                           context=context)

    def request_stop(self, signum: int, frame) -> None:
        """Signal handler (SIGINT, SIGTERM): end the run at the next spin."""
        self.stop_requested = True

    def done(self, mission: Mission, wall_elapsed: float) -> bool:
        """Return True when the run is over: stop requested, all instants, or its time."""
        if self.stop_requested:
            return True
        if self.steps is None:
            return False
        if self.args.sim_time:
            return mission.complete >= self.steps
        return wall_elapsed >= self.duration

    def status(self, mission: Mission, force: bool = False) -> None:
        """Redraw the status line at most every :data:`STATUS_PERIOD` s (unless ``force``)."""
        now = time.monotonic()
        latest = mission.latest()
        if self.args.quiet or latest is None or (now < self._next_status and not force):
            return
        self._next_status = now + STATUS_PERIOD
        print('\r' + status_line(*latest), end='', file=sys.stderr, flush=True)

    def finish(self, mission: Mission) -> None:
        """
        Write trajectory.csv, the plots and metrics.json to ``--out`` (if given).

        The wall time recorded (and the real-time factor) counts from the first
        logged instant: node start-up (imports, discovery) is not flying.
        """
        if not self.args.quiet:
            print(file=sys.stderr)
        rows = mission.complete if self.steps is None else min(mission.complete, self.steps)
        if self.args.out is None or rows == 0:
            return
        plant_params = {**self.params[PLANT_NODE], 'plant': self.plant}
        trajectory = mission.trajectory(self.plant, plant_params['integration_step'],
                                        mission.flown_wall_time(), rows,
                                        params_current(plant_params))
        self.args.out.mkdir(parents=True, exist_ok=True)
        limits = params_limits(self.params)
        write_csv(trajectory, self.args.out / 'trajectory.csv')
        plot_trajectory(trajectory, self.args.out, limits)
        missing = int(np.isnan(trajectory.measured[:, 0]).sum())
        if not missing:  # as auv_mpc_sim: metrics.json and the table
            metrics = trajectory_metrics(trajectory, limits)
            report = run_report(trajectory, metrics)
            if self.survey is not None:  # track and depth plots, per-leg figures
                report['mission'] = self.survey.write(trajectory, self.params, self.args.out)
            write_json(self.args.out / 'metrics.json', report)
            print(metrics_table(metrics), file=sys.stderr)
        print(f'wrote {rows} control instants to {self.args.out}'
              + (f' ({missing} not received: the log fell behind; no metrics)'
                 if missing else ''), file=sys.stderr)


def drain(executor: Executor, run: Run, mission: Mission,
          recorder: Optional[BagRecorder]) -> None:
    """
    Spin until the mission has the results of its last row and ``recorder`` its state.

    At most :data:`DRAIN_TIMEOUT` s.  The run ends on the mission's copy of a state;
    the step results of the row it completes, the recorder's copy of it (and of what
    came just before) and a latched set point of a run over in a few milliseconds
    may still wait in the executor.
    """
    rows = mission.complete if run.steps is None else min(mission.complete, run.steps)
    spin_until(executor, lambda: not mission.results_pending(rows) and (
        recorder is None or (recorder.odom_stamp >= mission.odom_stamp
                             and not recorder.missing_setpoints())), DRAIN_TIMEOUT)


def spin(run: Run, executor: Executor, mission: Mission,
         plant: Optional[PlantSimulator] = None) -> float:
    """Spin until the run is done (or the plant stops); return the wall time (s)."""
    gc.freeze()  # the nodes and modules live for the run: no collector scans them
    start = time.monotonic()
    while (rclpy.ok(context=mission.context) and not (plant is not None and plant.stopped)
           and not run.done(mission, time.monotonic() - start)):
        executor.spin_once(timeout_sec=0.1)
        if not run.args.sim_time:
            mission.publish_setpoints(time.monotonic() - start)
        run.status(mission)
    mission.mark_end()
    run.status(mission, force=True)
    return time.monotonic() - start

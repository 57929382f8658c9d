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
``auv_mpc_launch``: the plant and the three controllers, a mission, a log.

By default the four nodes run in this process on one executor
(:func:`~auv_mpc_ros.launcher.composition.run_in_process`); ``--processes``
starts them as child processes that talk over DDS on loopback
(:func:`~auv_mpc_ros.launcher.processes.run_processes`).  Either way a
:class:`~auv_mpc_ros.launcher.mission.Mission` node publishes the latched set
points, records every control instant, prints a status line, and on exit the
run is written as CSV + PNG with the headless simulator's writers.
"""

import argparse
import math
import os
from pathlib import Path
import signal
import sys
from typing import Optional, Sequence

from auv_mpc_ros.core.config import default_params_file
from auv_mpc_ros.core.scenarios import scenario_names, SETPOINT_NAMES
from auv_mpc_ros.launcher.composition import EXECUTORS, run_in_process
from auv_mpc_ros.launcher.processes import run_processes
from auv_mpc_ros.launcher.run import Run
from auv_mpc_ros.nodes import qos
from auv_mpc_ros.nodes.node_process import check_ros_arguments, error_line
from auv_mpc_ros.nodes.params import ParameterError
import rclpy
from rclpy.context import Context
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args


def parse_args(argv: Sequence[str]) -> argparse.Namespace:
    """Parse the command line of ``auv_mpc_launch`` (ROS arguments already removed)."""
    parser = argparse.ArgumentParser(
        prog='auv_mpc_launch',
        description='Run the AUV plant and its three MPC autopilots, in one process or four.')
    parser.add_argument('--params-file', type=Path, default=None,
                        help='ROS 2 params file (default: the installed config/auv_mpc.yaml)')
    parser.add_argument('--scenario', choices=scenario_names(), default=None,
                        help='scenario of config/scenarios.yaml (else hold set points)')
    parser.add_argument('--mission', help='survey mission file (YAML or CSV, or a name in '
                        'config/missions/, e.g. lawnmower.yaml) flown by the guidance node')
    parser.add_argument('--depth', type=float, help='held depth set point (m, positive down)')
    parser.add_argument('--heading', type=float,
                        help='held compass heading set point (rad, 0 = north, clockwise)')
    parser.add_argument('--deg', action='store_true', help='--heading is in degrees')
    parser.add_argument('--speed', type=float, help='held surge speed set point (m/s)')
    parser.add_argument('--plant', choices=('linear', 'remus100'), default=None,
                        help='plant model (default: the params file)')
    parser.add_argument('--duration', type=float, default=None,
                        help='run length (s; default: the scenario, else until Ctrl-C)')
    clock = parser.add_mutually_exclusive_group()
    clock.add_argument('--sim-time', dest='sim_time', action='store_true', default=True,
                       help='lockstep simulated time, as fast as possible (default)')
    clock.add_argument('--real-time', dest='sim_time', action='store_false',
                       help='real time: the plant on a steady clock, controllers at 5 Hz')
    parser.add_argument('--executor', choices=sorted(EXECUTORS), default='events',
                        help='in-process executor: events (rclpy.experimental.EventsExecutor, '
                             'default: about twice as fast in lockstep) or single '
                             '(SingleThreadedExecutor)')
    parser.add_argument('--processes', action='store_true',
                        help='run the four nodes as child processes (DDS over loopback)')
    parser.add_argument('--namespace', default='/' + qos.NAMESPACE, help='node namespace')
    parser.add_argument('--out', type=Path, default=None,
                        help='directory for trajectory.csv and the PNG plots')
    parser.add_argument('--bag', type=Path, default=None,
                        help='record the run as a rosbag2 MCAP bag in this new folder')
    parser.add_argument('--quiet', action='store_true', help='no status line')
    args = parser.parse_args(argv)
    if args.scenario is not None and any(
            getattr(args, name) is not None for name in SETPOINT_NAMES):
        parser.error('give either --scenario or held set points, not both')
    if args.mission is not None and (args.scenario is not None or any(
            getattr(args, name) is not None for name in SETPOINT_NAMES)):
        parser.error('--mission flies its own set points: no --scenario or held set points')
    for name in ('duration', *SETPOINT_NAMES):
        value = getattr(args, name)
        if value is not None and not math.isfinite(value):
            parser.error(f'--{name} must be a finite number, got {value}')
    if args.duration is not None and args.duration <= 0.0:
        parser.error(f'--duration must be positive, got {args.duration}')
    if args.deg and args.heading is not None:
        args.heading = math.radians(args.heading)
    return args


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``auv_mpc_launch``; 0 on success or Ctrl-C, 2 on bad input, 1 on failure."""
    argv = sys.argv if argv is None else ['auv_mpc_launch', *argv]
    try:
        check_ros_arguments(argv)
        args = parse_args(remove_ros_args(argv)[1:])
        run = Run(args, args.params_file or default_params_file())
    except (OSError, ValueError, _rclpy.RCLError) as error:
        print(f'auv_mpc_launch: error: {error_line(error)}', file=sys.stderr)
        return 2
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    # Ctrl-C and SIGTERM only set a flag: the loop ends, the nodes are torn down
    # and the log is written while the context is still valid (rclpy's own handler
    # would invalidate it under a running callback).
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, run.request_stop)
    context = Context()
    try:
        rclpy.init(args=argv, context=context, signal_handler_options=SignalHandlerOptions.NO)
        (run_processes if args.processes else run_in_process)(run, context)
    except (ParameterError, _rclpy.RCLError) as error:
        print(f'auv_mpc_launch: error: {error_line(error)}', file=sys.stderr)
        return 1
    finally:
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())

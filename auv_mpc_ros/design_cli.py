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

"""``auv_mpc_design``: print K_mpc and the closed-loop eigenvalues of the three MPCs."""

import argparse
import json
import sys
from typing import Optional, Sequence

from auv_mpc_ros.core.config import load_params
from auv_mpc_ros.core.report import design_report, format_report
from auv_mpc_ros.entry_points import run_command


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the design report; return the process exit code."""
    parser = argparse.ArgumentParser(
        prog='auv_mpc_design',
        description='Design the speed, steering and depth Laguerre MPCs from the params '
                    'file and print K_mpc and the closed-loop eigenvalues (eq. 15).')
    parser.add_argument('--params-file', help='ROS 2 params file (default: the installed '
                        'config/auv_mpc.yaml)')
    parser.add_argument('--json', action='store_true', help='print JSON instead of text')
    args = parser.parse_args(argv)
    return run_command('auv_mpc_design', lambda: _print_report(args))


def _print_report(args: argparse.Namespace) -> int:
    report = design_report(load_params(args.params_file))
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


if __name__ == '__main__':
    sys.exit(main())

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
The console scripts' common entry: Ctrl-C while the program loads exits quietly.

:func:`run_command` is the commands' common error handling: a user error is one
line and a non-zero exit status, never a traceback.

Every executable of ``setup.py`` is installed as a console script that calls
:func:`main`; :func:`main` looks up the real target by the executable's name
in the ``auv_mpc_ros.executables`` entry-point group (the same table) and
imports it.  The import of rclpy, numpy and the MPC core takes a second or
so; a SIGINT in that window would otherwise end in a KeyboardInterrupt
traceback.  Here it exits with status 130 (128 + SIGINT) and no traceback.
"""

from importlib.metadata import distribution, EntryPoint, PackageNotFoundError
from pathlib import Path
import sys
from typing import Callable, Mapping, Optional, Tuple, Type

#: Entry-point group that maps each executable to its ``module:function``.
GROUP = 'auv_mpc_ros.executables'
#: The distribution whose entry points are read (only its own: scanning every installed
#: distribution for the group takes ~0.1 s in a venv with the ROS wheels).
DISTRIBUTION = 'auv_mpc_ros'
#: Exit status of a program stopped by SIGINT before it could handle it.
INTERRUPTED = 130
#: Exit status and message prefix of each class of user error, for :func:`run_command`.
UserErrors = Mapping[Type[BaseException], Tuple[int, str]]
#: A file that cannot be read or written, a bad value: exit status 2.
USER_ERRORS: UserErrors = {OSError: (2, ''), ValueError: (2, '')}


def run_command(program: str, run: Callable[[], int], errors: UserErrors = USER_ERRORS) -> int:
    """
    Return ``run()``, the exit status of a command; a user error is one line, never a traceback.

    An exception of a class of ``errors`` (the first that matches, in order) prints
    ``PROGRAM: error: PREFIX MESSAGE`` as one line on stderr and returns its status;
    Ctrl-C returns :data:`INTERRUPTED`.  Anything else is a bug and propagates.
    """
    try:
        return run()
    except KeyboardInterrupt:
        return INTERRUPTED
    except tuple(errors) as error:
        status, prefix = next(value for kind, value in errors.items() if isinstance(error, kind))
        print(f'{program}: error: {prefix}' + ' '.join(str(error).split()), file=sys.stderr)
        return status


def _entry_point(name: str) -> Optional[EntryPoint]:
    """Return the entry point of executable ``name`` in :data:`GROUP`, None if there is none."""
    try:
        matches = distribution(DISTRIBUTION).entry_points.select(group=GROUP, name=name)
    except PackageNotFoundError:
        return None
    return next(iter(matches), None)


def main(name: Optional[str] = None) -> int:
    """Run the executable ``name`` (default: this program's name); 130 on an early Ctrl-C."""
    name = name or Path(sys.argv[0]).name
    try:
        entry = _entry_point(name)
        if entry is None:
            print(f'{name}: not an executable of auv_mpc_ros (reinstall the package?)',
                  file=sys.stderr)
            return 1
        return entry.load()()
    except KeyboardInterrupt:
        return INTERRUPTED


if __name__ == '__main__':
    sys.exit(main(sys.argv.pop(1)) if len(sys.argv) > 1 else 1)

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
Running a node as its own process: :func:`run_node` (the Jazzy main) and its ROS arguments.

Also :func:`spin_until`, the bounded spin of the launcher, the tools and the tests.
"""

import ctypes
import gc
import os
import re
import signal
import sys
import time
from typing import Callable, List, Optional, Sequence

from auv_mpc_ros.core.config import read_params_file
from auv_mpc_ros.nodes import qos
import rclpy
from rclpy.exceptions import InvalidNamespaceException, InvalidNodeNameException
from rclpy.executors import Executor
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

#: Wall seconds between two looks at the stop flag while a node spins (shutdown latency).
_STOP_POLL = 0.1
_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class _Interrupted(BaseException):
    """A stop signal while the node is built (a BaseException: no handler swallows it)."""


def params_files(args: Optional[Sequence[str]] = None) -> List[str]:
    """Return the ``--params-file`` paths among the ROS arguments of ``args`` (or sys.argv)."""
    args = list(sys.argv if args is None else args)
    files, in_ros_args = [], False
    for i, arg in enumerate(args):
        if arg == '--ros-args':
            in_ros_args = True
        elif arg == '--':
            in_ros_args = False
        elif in_ros_args and arg == '--params-file' and i + 1 < len(args):
            files.append(args[i + 1])
    return files


def error_line(error: BaseException) -> str:
    """Return ``error`` as one line, without rcl's ``, at /path/file.c:123`` trail."""
    text = ' '.join(str(error).split())
    return re.sub(r',? at [^ ,]+\.c:\d+', '', text)


def check_ros_arguments(args: Optional[Sequence[str]] = None) -> None:
    """
    Check the params files and the namespace remapping among the ROS arguments.

    What rcl would refuse with a traceback-prone error and log lines of its own
    is refused here first, with one message (ValueError or OSError naming the
    file or the namespace).  ``args`` defaults to sys.argv.
    """
    args = list(sys.argv if args is None else args)
    for path in params_files(args):
        read_params_file(path)
    for i, arg in enumerate(args[:-1]):
        rule = args[i + 1]
        if arg in ('-r', '--remap') and rule.split(':=')[0].rsplit(':', 1)[-1] == '__ns':
            qos.checked_namespace(rule.split(':=', 1)[-1])


#: Environment variable naming the launcher process of a node it started (``--processes``).
LAUNCHER_PID_ENV = 'AUV_MPC_LAUNCHER_PID'
_PR_SET_PDEATHSIG = 1  # prctl(2) option: the signal a process gets when its parent dies


def stop_with_launcher() -> None:
    """
    End this node (SIGTERM) when the launcher that started it dies, however it dies.

    A child of ``auv_mpc_launch --processes`` runs in a session of its own (a
    Ctrl-C in the terminal reaches only the launcher, which stops its children
    itself), so a launcher killed with SIGKILL would leave a vehicle flying with
    nobody watching.  Linux only (prctl); no effect without :data:`LAUNCHER_PID_ENV`.
    """
    launcher = os.environ.get(LAUNCHER_PID_ENV, '')
    if not launcher.isdigit() or not sys.platform.startswith('linux'):
        return
    ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != int(launcher):  # it died before the prctl
        os.kill(os.getpid(), signal.SIGTERM)


def run_node(factory: Callable[..., Node], name: str, args=None) -> int:
    """
    Spin the node ``factory()`` builds until SIGINT / SIGTERM; return the exit code.

    The Jazzy pattern (``rclpy.init``, spin, destroy, ``try_shutdown``), plus
    one line on stderr and exit code 1 when the ROS arguments (params file,
    remapping, namespace) or a parameter are invalid.  The node spins on rclpy's
    EventsExecutor (a lockstep step across processes costs half the CPU of the
    SingleThreadedExecutor's wait-set rebuilding).  The signals only set a
    flag that the spin loop polls: rclpy's default handler would raise
    KeyboardInterrupt wherever the interpreter happens to be (in a callback,
    or in a garbage-collected rclpy Task's ``__del__``, which prints
    "Exception ignored ... Traceback") and shut the context down under a
    running callback.  A signal while ``factory()`` still builds the node ends
    the build at once, and like a signal while it spins with exit code 0 (a stop
    asked for; ``ros2 launch`` reports it as a clean finish), no traceback.
    """
    stop = []

    def interrupt(signum: int, frame) -> None:
        raise _Interrupted(signal.Signals(signum).name)

    # While the node is built (its MPC designs take seconds on a loaded machine) a signal
    # ends the build at once; once it spins, a signal only sets the flag.
    previous = {signum: signal.signal(signum, interrupt) for signum in _STOP_SIGNALS}
    stop_with_launcher()
    executor = node = None
    try:
        check_ros_arguments(args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        node = factory()
        executor = EventsExecutor()
        executor.add_node(node)
        gc.freeze()  # the start-up objects live as long as the node: no collector scans them
        for signum in _STOP_SIGNALS:
            signal.signal(signum, lambda *_: stop.append(True))
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=_STOP_POLL)
    except _Interrupted:
        return 0
    except (OSError, ValueError, _rclpy.RCLError, InvalidNamespaceException,
            InvalidNodeNameException) as error:  # ParameterError is a ValueError
        print(f'{name}: {error_line(error)}', file=sys.stderr)
        return 1
    finally:
        for signum in _STOP_SIGNALS:  # no interruption of the clean-up
            signal.signal(signum, lambda *_: stop.append(True))
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    return 0


def spin_until(executor: Executor, predicate: Callable[[], bool], timeout: float) -> bool:
    """Spin ``executor`` until ``predicate()`` holds or ``timeout`` wall seconds pass."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.02)
    return True

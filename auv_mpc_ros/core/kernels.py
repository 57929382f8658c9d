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
The plants' compiled kernels: built ahead of time with the package, else by numba just in time.

The plants integrate in compiled code: the functions decorated :func:`kernel` in
:data:`KERNEL_SOURCES`.  Compiled by numba just in time, they cost every process
~0.45 s before the first step even from numba's cache (numba's import, its typing
registries, and scipy.linalg, which those import): half the start-up of a run.
So installing the package (``pip install``, ``colcon build``: ``setup.py``'s
build step runs ``python -m auv_mpc_ros.core.kernels DIR``) also compiles the
kernels called from Python ahead of time (numba.pycc, the same LLVM code) into
one extension module ``auv_mpc_ros.core._kernels_<digest>``, which loads in
microseconds and needs neither numba nor scipy.  ``<digest>`` is the SHA-256 of
the kernels' source (and of this file), so an extension built from other source
is never found: a stale build cannot run.  Without the extension (a source
checkout, a build without numba or a C compiler, or ``AUV_MPC_ROS_JIT=1``) the
kernels are compiled just in time, as before; results are the same bit for bit
(tested).
"""

import hashlib
import importlib
import os
from pathlib import Path
import sys
from typing import Callable

#: The modules of the kernels (in this folder), in the order they import each other.
KERNEL_SOURCES = ('actuators.py', 'remus100_dynamics.py', 'linear_plant.py')
#: Set to 1 to use numba's JIT even where the extension is installed.
JIT_VARIABLE = 'AUV_MPC_ROS_JIT'
#: The kernels called from Python, with their numba signatures: the extension's exports.
SIGNATURES = {
    'remus100_dynamics': {
        'integrate': 'i8(f8[:], f8[:], f8[:], f8[:, :], f8[:], f8[:], f8[:], f8, i8)',
        'derivative': 'void(f8[:], f8[:], f8[:], f8[:, :], f8[:], f8[:], f8[:], f8[:])',
        'rpm_for_thrust': 'f8(f8, f8, f8, f8, f8)',
        'surge_through_water': 'f8(f8[:], f8[:])',
    },
    'linear_plant': {
        'integrate_linear': 'void(f8[:], i8[:], f8[:, :], f8[:, :], f8[:], f8, i8)',
    },
}
_HERE = Path(__file__).resolve().parent


def extension_name() -> str:
    """Return the name of the extension module built from the kernels' present source."""
    digest = hashlib.sha256()
    for name in KERNEL_SOURCES + (Path(__file__).name,):
        digest.update((_HERE / name).read_bytes())
    return f'_kernels_{digest.hexdigest()[:16]}'


def _extension():
    if os.environ.get(JIT_VARIABLE) == '1':
        return None
    try:
        return importlib.import_module(f'{__package__}.{extension_name()}')
    except ImportError:
        return None


_EXTENSION = _extension()
#: How the kernels of this process are compiled.
COMPILED_BY = f'ahead of time: {_EXTENSION.__name__}' if _EXTENSION else 'numba jit'


def build_identity() -> str:
    """Return what tells this process's compiled kernels from any other build of them."""
    if _EXTENSION is None:
        import numba
        return f'numba {numba.__version__} jit'
    stat = os.stat(_EXTENSION.__file__)
    return f'{_EXTENSION.__file__} {stat.st_size} {stat.st_mtime_ns}'


def kernel(function: Callable) -> Callable:
    """
    Decorate a numerical kernel: its ahead-of-time build, else numba's ``njit(cache=True)``.

    A kernel the extension does not export (one only called by other kernels)
    stays a plain Python function beside the extension: nothing calls it there.
    """
    if _EXTENSION is not None:
        return getattr(_EXTENSION, function.__name__, function)
    from numba import njit  # only here: ~0.15 s to import
    return njit(cache=True)(function)


def build(output_dir: str) -> Path:
    """
    Compile the exported kernels ahead of time into ``output_dir``; return the module file.

    Needs numba and a C compiler, and ``AUV_MPC_ROS_JIT=1`` before the kernel
    modules are imported (so that they are numba functions to compile), as in
    ``python -m auv_mpc_ros.core.kernels OUTPUT_DIR``.
    """
    from numba.pycc import CC
    modules = {name: importlib.import_module(f'{__package__}.{name}') for name in SIGNATURES}
    cc = CC(extension_name(), source_module=f'{__package__}.kernels')
    cc.output_dir = output_dir
    for module_name, exports in SIGNATURES.items():
        for name, signature in exports.items():
            cc.export(name, signature)(getattr(modules[module_name], name).py_func)
    cc.compile()
    return next(Path(output_dir).glob(extension_name() + '.*'))


if __name__ == '__main__':
    os.environ[JIT_VARIABLE] = '1'  # before the kernel modules are imported by build()
    print(build(sys.argv[1]))

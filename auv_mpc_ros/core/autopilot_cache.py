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
A content-addressed cache of built autopilots: a run starts without designing anything.

Building the autopilot of the shipped params file (15 controllers: the remus100
linearisations, the Laguerre designs, the constraint matrices, the Kalman gains)
takes ~0.05 s of CPU (more with the vehicle files read); loading it from the
cache ~2 ms.  :func:`cached_autopilot` returns exactly what
``Autopilot.from_params`` returns, bit for bit, because an entry is found only
under the SHA-256 of everything the build depends on:

- the params (after :func:`~auv_mpc_ros.core.autopilot.match_plant`), as JSON
  with floats written exactly;
- the bytes of every file a string parameter names (vehicle files, identified
  models) and of every shipped vehicle file;
- the source of the whole package, the build of its compiled kernels
  (:mod:`auv_mpc_ros.core.kernels`), the installed Python, numpy, scipy and
  daqp, the machine and the BLAS thread settings.

So a changed parameter, file, code or library is another key (a miss and a
fresh build), never a stale hit.  Each entry also carries the SHA-256 of its
payload: a truncated, corrupt or foreign file is rebuilt over, never loaded.
Entries are written atomically (a temporary file renamed); the newest
:data:`MAX_ENTRIES` are kept.  A cache that cannot be read or written costs
only the build.

Location: ``$AUV_MPC_ROS_CACHE`` if set (``off`` disables the cache), else
``$XDG_CACHE_HOME/auv_mpc_ros/autopilots``, else
``~/.cache/auv_mpc_ros/autopilots``.  Entries are pickles: the folder must be
as private as the user's home (it is created with mode 0700).
"""

import hashlib
import importlib.util
import json
import os
from pathlib import Path
import pickle
import platform
import sys
import tempfile
from typing import Any, Iterator, Mapping, Optional

import numpy as np

from .autopilot import Autopilot
from .kernels import build_identity
from .vehicle_file import vehicle_path, vehicles_dir

#: Environment variable naming the cache folder, or ``off``.
CACHE_VARIABLE = 'AUV_MPC_ROS_CACHE'
#: Entries kept (about 2 MB each for the shipped params), newest used first.
MAX_ENTRIES = 8
#: First line of an entry; bumped when the layout of an entry changes.
_MAGIC = b'auv_mpc_ros autopilot 1\n'
_SUFFIX = '.autopilot'
_PACKAGE = Path(__file__).resolve().parent.parent
_THREAD_VARIABLES = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')


def cache_dir() -> Optional[Path]:
    """Return the cache folder (see the module docstring), None when the cache is off."""
    chosen = os.environ.get(CACHE_VARIABLE, '')
    if chosen == 'off':
        return None
    if chosen:
        return Path(chosen).expanduser()
    base = os.environ.get('XDG_CACHE_HOME')
    if not base:
        try:
            base = Path.home() / '.cache'
        except (KeyError, RuntimeError):  # no home directory: no cache
            return None
    return Path(base) / 'auv_mpc_ros' / 'autopilots'


def _strings(value: Any) -> Iterator[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, Mapping):
        for item in value.values():
            yield from _strings(item)
    elif isinstance(value, (list, tuple)):
        for item in value:
            yield from _strings(item)


def _file_digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _installed(module: str) -> str:
    """Return the file of an installed module with its size and time: new on any reinstall."""
    origin = importlib.util.find_spec(module).origin
    stat = os.stat(origin)
    return f'{origin} {stat.st_size} {stat.st_mtime_ns}'


def _library_versions() -> Mapping[str, str]:
    # The compiled plant linearised, and the libraries of the design (scipy is not
    # imported on a hit: its installed files stand for its version).
    return {'python': sys.version, 'numpy': np.__version__, 'kernels': build_identity(),
            'scipy': _installed('scipy'), 'daqp': _installed('daqp')}


def cache_key(params_by_node: Mapping[str, Mapping[str, Any]]) -> str:
    """
    Return the SHA-256 (hex) of everything ``Autopilot.from_params(params_by_node)`` reads.

    :param params_by_node: the params as given to the build (after ``match_plant``).
    """
    named = {}
    for text in sorted(set(_strings(params_by_node))):
        try:
            path = vehicle_path(text)
            if path.is_file():
                named[text] = [str(path.resolve()), _file_digest(path)]
        except (OSError, ValueError):
            continue  # not a file name: the string itself is in the params part
    shipped = sorted(vehicles_dir().glob('*')) if vehicles_dir().is_dir() else []
    source = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob('*.py')):
        source.update(str(path.relative_to(_PACKAGE)).encode() + b'\0' + path.read_bytes())
    document = {
        'params': params_by_node,
        'named_files': named,
        'shipped_vehicles': {path.name: _file_digest(path) for path in shipped if path.is_file()},
        'source': source.hexdigest(),
        'libraries': _library_versions(),
        'machine': [platform.node(), platform.machine(), platform.platform()],
        'threads': {name: os.environ.get(name) for name in _THREAD_VARIABLES},
    }
    text = json.dumps(document, sort_keys=True, default=repr, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _load(path: Path) -> Optional[Autopilot]:
    """Return the autopilot of entry ``path``; None if it is missing, corrupt or foreign."""
    try:
        data = path.read_bytes()
    except OSError:
        return None
    header_end = len(_MAGIC) + 65
    if not data.startswith(_MAGIC) or len(data) < header_end:
        return None
    digest, payload = data[len(_MAGIC):header_end - 1], data[header_end:]
    if hashlib.sha256(payload).hexdigest().encode() != digest:
        return None
    try:
        autopilot = pickle.loads(payload)
    except Exception:  # noqa: B902 (any failure to unpickle is a miss, rebuilt over)
        return None
    return autopilot if isinstance(autopilot, Autopilot) else None


def _store(folder: Path, path: Path, autopilot: Autopilot) -> None:
    """Write the entry atomically and keep the newest :data:`MAX_ENTRIES`; errors ignored."""
    payload = pickle.dumps(autopilot, protocol=pickle.HIGHEST_PROTOCOL)
    digest = hashlib.sha256(payload).hexdigest().encode()
    temporary = None
    try:
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=folder, suffix='.tmp', delete=False) as stream:
            temporary = Path(stream.name)
            stream.write(_MAGIC + digest + b'\n' + payload)
        os.replace(temporary, path)
        temporary = None
        entries = sorted(folder.glob('*' + _SUFFIX), key=lambda p: p.stat().st_mtime,
                         reverse=True)
        for old in entries[MAX_ENTRIES:]:
            old.unlink()
    except OSError:
        pass  # a cache that cannot be written only costs the next start-up the build
    finally:
        if temporary is not None:
            temporary.unlink(missing_ok=True)


def cached_autopilot(params_by_node: Mapping[str, Mapping[str, Any]]) -> Autopilot:
    """
    Return ``Autopilot.from_params(params_by_node)``, from the cache when it holds that build.

    The autopilot returned is never stepped (as a fresh build); a miss builds,
    stores the result and returns it.  ValueError from the build passes through.
    """
    folder = cache_dir()
    if folder is None:
        return Autopilot.from_params(params_by_node)
    path = folder / (cache_key(params_by_node) + _SUFFIX)
    autopilot = _load(path)
    if autopilot is not None:
        try:
            os.utime(path)  # newest used: pruned last
        except OSError:
            pass
        return autopilot
    autopilot = Autopilot.from_params(params_by_node)
    _store(folder, path, autopilot)
    return autopilot

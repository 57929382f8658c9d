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
The files a run leaves behind: a folder checked before the run, strict JSON.

``json.dump`` writes NaN and infinity as the bare tokens ``NaN`` and
``Infinity``, which are not JSON; a metric that does not exist (no
overshoot of a step never taken) is written as ``null`` instead.
"""

import json
import math
import os
from pathlib import Path
import tempfile
from typing import Any


def check_writable(folder: os.PathLike, option: str = '--out') -> Path:
    """Create ``folder`` if needed and check a file can be written there (OSError if not)."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as error:
        raise OSError(f'{option} {folder}: cannot write there '
                      f'({error.strerror or error})') from None
    return folder


def strict_json(value: Any) -> Any:
    """Return ``value`` with every non-finite float (in dicts, lists, tuples) replaced by None."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {key: strict_json(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(item) for item in value]
    return value


def write_json(path: os.PathLike, value: Any) -> None:
    """Write ``value`` as strict JSON (non-finite numbers as null), indented."""
    with open(path, 'w') as stream:
        json.dump(strict_json(value), stream, indent=2, allow_nan=False)
        stream.write('\n')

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

"""Licence headers (ament_copyright is not on PyPI, so the check is done here)."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEADER = (
    '# Copyright 2026 The auv_mpc_ros authors\n'
    '#\n'
    '# Licensed under the Apache License, Version 2.0 (the "License");\n')
SKIPPED = {'.venv', 'build', 'install', 'log', '.git'}


def python_files():
    return sorted(
        path for path in ROOT.rglob('*.py')
        if not SKIPPED.intersection(path.relative_to(ROOT).parts) and path.stat().st_size)


@pytest.mark.linter
def test_every_python_file_has_the_apache_header():
    files = python_files()
    assert len(files) > 5
    missing = [str(path.relative_to(ROOT)) for path in files
               if not path.read_text().startswith(HEADER)]
    assert missing == []

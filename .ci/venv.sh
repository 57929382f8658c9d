#!/usr/bin/env bash
# Create (if missing) and update the project virtualenv .venv with the package, the ROS 2
# Jazzy wheels and the test tools.  Idempotent: dependencies are reinstalled only when
# setup.py changes; the package itself is reinstalled every time (a few seconds).
set -euo pipefail
cd "$(dirname "$0")/.."

pick_python() {
  for candidate in "${PYTHON:-}" python3.12 python3.11 python3.10 python3; do
    [ -n "$candidate" ] || continue
    if "$candidate" -c 'import sys; sys.exit(not (3, 10) <= sys.version_info[:2] <= (3, 12))' \
        >/dev/null 2>&1; then
      echo "$candidate"
      return
    fi
  done
  echo 'error: need Python 3.10, 3.11 or 3.12 (the ROS 2 Jazzy wheels); set PYTHON=' >&2
  exit 1
}

if [ ! -x .venv/bin/python ]; then
  "$(pick_python)" -m venv .venv
  .venv/bin/python -m pip install -q --upgrade pip 'setuptools<80' wheel
fi
stamp=.venv/.auv_mpc_ros-deps
want=$(sha256sum setup.py | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  .venv/bin/python -m pip install -q '.[ros,test]'
  echo "$want" > "$stamp"
fi
.venv/bin/python -m pip install -q --no-deps --no-build-isolation --force-reinstall .

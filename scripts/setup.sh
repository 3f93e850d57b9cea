#!/usr/bin/env bash
# The quick start's first command: install the Debian packages, build, and run
# the main job (formtune reproduce).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target formtune   # the tests and benchmarks build with scripts/test.sh
# The Python module (docs/python.md): built in build/python and made importable
# in .venv, a virtual environment over Debian's Python and its packages
# (numpy, matplotlib, pytest) whose formtune.pth points at build/python.
if grep -q '^FORMTUNE_PYTHON_DIR:INTERNAL=' build/CMakeCache.txt; then
  cmake --build build -j "$(nproc)" --target formtune_python
  [ -x .venv/bin/python ] || /usr/bin/python3 -m venv --system-site-packages --without-pip .venv
  site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  echo "$PWD/build/python" > "$site/formtune.pth"
  .venv/bin/python -c 'import formtune'
  echo "setup: 'import formtune' works in .venv/bin/python (or after: source .venv/bin/activate)"
else
  echo "setup: the Python module is not configured (needs pybind11-dev and python3-dev)"
fi
build/formtune reproduce "$@"

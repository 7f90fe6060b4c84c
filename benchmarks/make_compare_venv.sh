#!/usr/bin/env bash
# Builds benchmarks/.venv-compare: a venv layered on the project's .venv (its torch,
# numpy, gymnasium, pettingzoo and the built formation_env are visible through a .pth
# file), plus MPE2 and VMAS from PyPI. pip sees the project venv's torch and does not
# download another one; the project venv itself is not changed.
#
#   scripts/setup.sh dev && bash benchmarks/make_compare_venv.sh
#   benchmarks/.venv-compare/bin/python benchmarks/compare.py
set -euo pipefail
cd "$(dirname "$0")/.."
py=.venv/bin/python
[ -x "$py" ] || { echo "no .venv: run scripts/setup.sh first" >&2; exit 1; }
base=$("$py" -c 'import sys; print(sys.base_prefix)')
ver=$("$py" -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')
site=$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
"$base/bin/$ver" -m venv --clear benchmarks/.venv-compare
cmp=benchmarks/.venv-compare
"$cmp/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])' > /dev/null
# `site.addsitedir` (not a bare path) so that the project venv's own .pth files (the
# editable formation_env install) are processed too.
echo "import site; site.addsitedir('$(cd "$site" && pwd)')" > "$("$cmp/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/_project_venv.pth"
"$cmp/bin/python" -m pip install -q --upgrade pip
# Pinned: mpe2 1.2 renamed simple_spread_v3 (the issue's MPE2 row) to simple_spread_v4;
# vmas at the version the README's table was measured with.
"$cmp/bin/python" -m pip install "mpe2==1.1.1" "vmas==1.5.2"
"$cmp/bin/python" -c "import mpe2, vmas, formation_env; print('mpe2', mpe2.__file__); print('vmas', vmas.__file__); print('formation_env', formation_env.__file__)"

#!/usr/bin/env bash
# Installs the peers benchmarks/bench_solver.py races against, beyond scipy:
# numbalsoda (its DOP853 and LSODA are Fortran/C++ built from source here, so
# it needs gfortran and cmake) and numba, into the project's .venv.  Neither
# is a dependency of hexcpg; bench_solver.py runs without them and says so.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
DEBS=(gfortran cmake g++)
missing=()
for pkg in "${DEBS[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
.venv/bin/python -m pip install -q "numba>=0.59" "numbalsoda>=0.3.4"
echo "setup_peers: numba and numbalsoda installed in .venv"

#!/usr/bin/env bash
# Build the sdist and the wheel of this checkout, install a distribution into a fresh virtual
# environment and run .ci/smoke_installed.py against it from an empty folder.
#
#   .ci/install_smoke.sh [wheel|sdist]    (default: wheel)
#
# Run with the CI venv active (`python -m build` is installed into it). The fresh venv gets
# the distribution with its declared dependencies and nothing else, so a dependency missing
# from pyproject.toml fails here (about 40 s of pip on two cores, then the checks).
set -euo pipefail
kind="${1:-wheel}"
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/rotorfmu-install.XXXXXX")"
trap 'rm -rf "$work"' EXIT

python -m pip install --quiet build >"$work/pip.log" 2>&1 || { cat "$work/pip.log"; exit 1; }
# python -m build makes the sdist first and the wheel from that sdist.
python -m build --outdir "$work/dist" "$root" >"$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
case "$kind" in
    wheel) dist=("$work"/dist/rotorfmu-*.whl) ;;
    sdist) dist=("$work"/dist/rotorfmu-*.tar.gz) ;;
    *) echo "install_smoke.sh: unknown kind '$kind' (wheel or sdist)" >&2; exit 2 ;;
esac
echo "built $(cd "$work/dist" && ls | tr '\n' ' ')"

python -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet "${dist[0]}" >"$work/pip.log" 2>&1 || { cat "$work/pip.log"; exit 1; }
"$work/venv/bin/python" -m pip check

mkdir "$work/empty"
cd "$work/empty"
# The installed package builds its FMUs into the user cache; keep this run's apart.
export XDG_CACHE_HOME="$work/cache" ROTORFMU_CACHE="$work/cache/rotorfmu"
unset ROTORFMU_FMU_DIR ROTORFMU_FMU_SOURCES
PATH="$work/venv/bin:$PATH" "$work/venv/bin/python" "$root/.ci/smoke_installed.py"

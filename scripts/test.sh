#!/usr/bin/env bash
# The test command: installs what the tests need, then runs every test with the release
# profile (the physics tests are too slow unoptimised; the binary shares the same build).
set -euo pipefail
cd "$(dirname "$0")/.."

# Python + meshio: the independent VTK reader of tests/vtk_round_trip.rs.
if ! python3 -c "import meshio" 2>/dev/null; then
  python3 -m pip install --quiet --disable-pip-version-check meshio
fi

cargo test --release --locked "$@"

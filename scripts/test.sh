#!/usr/bin/env bash
# The test command: installs what the tests need, then runs every test with the release
# profile (the physics tests are too slow unoptimised; the binary shares the same build).
set -euo pipefail
cd "$(dirname "$0")/.."

# Python + meshio: the independent VTK reader of tests/vtk_round_trip.rs.
if ! python3 -c "import meshio" 2>/dev/null; then
  python3 -m pip install --quiet --disable-pip-version-check meshio
fi

# The app's tests: lavapipe (software Vulkan) for wgpu, Xvfb + ImageMagick for the real-window
# test, and the X libraries winit opens at run time. Nothing here is needed to build.
need=()
command -v Xvfb >/dev/null || need+=(xvfb)
command -v import >/dev/null || need+=(imagemagick)
compgen -G "/usr/share/vulkan/icd.d/lvp_icd.*.json" >/dev/null || need+=(mesa-vulkan-drivers)
for lib in libvulkan.so.1:libvulkan1 libxkbcommon-x11.so.0:libxkbcommon-x11-0 libXcursor.so.1:libxcursor1 \
           libXi.so.6:libxi6 libXrandr.so.2:libxrandr2; do
  { ldconfig -p 2>/dev/null || /sbin/ldconfig -p; } | grep -q "${lib%%:*}" || need+=("${lib##*:}")
done
if ((${#need[@]})); then
  if [ "$(id -u)" = 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    sudo apt-get update -qq
    sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
  else
    echo "scripts/test.sh: the app tests need: ${need[*]} (apt-get install them as root)" >&2
    exit 1
  fi
fi

cargo test --release --locked "$@"

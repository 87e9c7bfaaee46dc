#!/usr/bin/env bash
# Installs what the tests need beyond the Rust toolchain, from the package registries only:
# Debian packages (when run as root) and a Python virtual environment at .venv with the
# independent readers the tests check our files with. Idempotent: a second run is quick.
set -euo pipefail
cd "$(dirname "$0")/.."

# liburdfdom-tools: check_urdf for the wheelchair; mesa-vulkan-drivers: llvmpipe's Vulkan, on
# which the Rerun viewer renders screenshots with no display or GPU (record/tests).
debs=(liburdfdom-tools mesa-vulkan-drivers)
missing=()
for d in "${debs[@]}"; do
  dpkg -s "$d" >/dev/null 2>&1 || missing+=("$d")
done
if [ "${#missing[@]}" -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    echo "setup: please install the Debian packages: ${missing[*]}" >&2
    exit 1
  fi
fi

if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
stamp=.venv/.requirements-installed
if [ ! -f "$stamp" ] || ! cmp -s scripts/requirements-test.txt "$stamp"; then
  .venv/bin/pip install -q --disable-pip-version-check -r scripts/requirements-test.txt
  cp scripts/requirements-test.txt "$stamp"
fi

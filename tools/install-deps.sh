#!/usr/bin/env bash
# Installs the Debian 12 packages Granary builds against, and only those that are missing.
# Non-interactive; does nothing (and touches no package list) when everything is present.
set -euo pipefail

packages=(
    build-essential cmake ninja-build pkg-config git
    libvtk9-dev libopenvdb-dev libboost-iostreams-dev libcgal-dev libopenexr-dev libembree-dev
    libpng-dev
    libglm-dev libtbb-dev libcli11-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
    libzstd-dev liblz4-dev libxxhash-dev libfast-float-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    clang-14 libclang-rt-14-dev clang-format clang-tidy
    libegl-dev libgl-dev libepoxy-dev libgbm-dev libegl-mesa0 libgl1-mesa-dri
    xvfb xauth libx11-dev
    python3-jsonschema python3-vtk9 python3-numpy python3-openvdb
)

missing=()
for p in "${packages[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
    echo "install-deps: all ${#packages[@]} packages present"
    exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
sudo=""
[[ $(id -u) -eq 0 ]] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"

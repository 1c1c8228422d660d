#!/usr/bin/env bash
# Installs every Debian 12 package that building, running and testing aerowatch need.
# Idempotent: packages already present are left alone; safe to run twice.
set -euo pipefail

packages=(
  slurm-wlm munge  # tests/slurm_test.cpp stands up a one-node cluster
  build-essential cmake ninja-build pkg-config git clang clang-format libclang-rt-14-dev
  libopencv-dev libeigen3-dev
  libavformat-dev libavcodec-dev libavutil-dev libswscale-dev ffmpeg
  libglfw3-dev libosmesa6-dev libgl-dev libimgui-dev
  libcli11-dev nlohmann-json3-dev libspdlog-dev libstb-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  xvfb xauth
  chromium  # tests/report_browser_test.cpp opens the report headless
  file  # cpack -G DEB (dpkg-shlibdeps lists the Depends)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
$SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends "${missing[@]}"

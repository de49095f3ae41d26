#!/usr/bin/env bash
# Installs every system dependency of mesoshock on a Debian 12 machine, from Debian's archive
# only. Idempotent: packages already present are left as they are.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  libeigen3-dev libhdf5-dev libsqlite3-dev sqlite3
  libgtest-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  libpng-dev zlib1g-dev clang-format python3 openssl libssl-dev
  # Figures: cairo draws them, in DejaVu Sans; docs/python.md's examples read the outputs.
  libcairo2-dev fonts-dejavu-core python3-pandas python3-h5py python3-meshio
  # cpack -G DEB computes the package's Depends with dpkg-shlibdeps (dpkg-dev) and file.
  dpkg-dev file
  # The Slurm executor's tests start a one-host cluster (slurmctld, slurmd) with munged.
  slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "bootstrap: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "bootstrap: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

#!/usr/bin/env bash
# Installs the training corpus: the Debian font packages listed in debian-font-packages.txt
# (about 1.3 GB download, ~4 minutes). Run as root on Debian/Ubuntu.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
apt-get update
# shellcheck disable=SC2046
DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(grep -v '^#' "$here/debian-font-packages.txt")
echo "installed $(grep -vc '^#' "$here/debian-font-packages.txt") font packages"

#!/usr/bin/env bash
# System packages the project needs on Debian/Ubuntu: cairo for cairosvg, the DejaVu fonts
# (test inputs and a default font), URW base35 (a Type 1 font for the tests; it is part
# of the training corpus) and Chromium (the browser test drives it headless through
# Playwright; Playwright's own browser download is not used) and tesseract (the outside
# reader of fonts set in text, for the random-font tests) and FontForge (its validate() judges
# the generated fonts' outlines). Installs only what is
# missing; needs root for that.
set -euo pipefail
need=()
for pkg in libcairo2 fonts-dejavu-core fonts-urw-base35 chromium tesseract-ocr fontforge python3-fontforge; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${need[@]}"
fi

#!/usr/bin/env bash
# Install Debian's dieharder (the third-party battery the hash table quotes). Idempotent.
set -euo pipefail
if command -v dieharder >/dev/null 2>&1; then
  echo "dieharder already installed: $(command -v dieharder)"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq dieharder
dieharder -l | head -3

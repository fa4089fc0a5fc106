#!/usr/bin/env bash
# Install the headless browser the browser tests (pytest -m browser) drive:
# Debian's `chromium` package, /usr/bin/chromium. Idempotent: does nothing when it is
# already there. Needs root (CI runs as root); no browser download of a test tool's own.
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
    echo "install_browser: /usr/bin/chromium present: $(/usr/bin/chromium --version 2>/dev/null || true)"
    exit 0
fi
SUDO=""
if [ "$(id -u)" != "0" ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends chromium fonts-dejavu-core
/usr/bin/chromium --version

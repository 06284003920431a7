#!/usr/bin/env bash
# Chromium and its driver for the explorer's browser tests and pictures (`make chromium`, which
# `make test` and `make screenshots` run first). Both there: nothing to do. Missing: installed
# from Debian's packages with apt-get where this can be done (as root, with apt-get); elsewhere
# (not root, no apt-get: macOS, a user's account on a lab server) one line says that the browser
# tests will be skipped and how to enable them, and the exit status is 0; under CI (CI set and
# not "false" or "0") a missing browser is a failure, exit 1.
#
# usage: tools/chromium.sh [CHROMIUM CHROMEDRIVER]
#   the paths looked for; by default Debian's, those study.app.explorer.screenshot uses
set -euo pipefail
chromium=${1:-/usr/bin/chromium}
driver=${2:-/usr/bin/chromedriver}

missing() {
	local m=()
	[ -x "$chromium" ] || m+=("$chromium")
	[ -x "$driver" ] || m+=("$driver")
	echo "${m[*]:-}"
}

need=$(missing)
[ -z "$need" ] && exit 0

uid=$(id -u 2>/dev/null || echo unknown)
if [ "$uid" = 0 ] && command -v apt-get >/dev/null 2>&1; then
	echo "installing chromium and chromium-driver (Debian) for the explorer in a headless browser"
	apt-get update -q
	DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium chromium-driver
	need=$(missing)
	if [ -n "$need" ]; then
		echo "error: apt-get installed chromium and chromium-driver but ${need// / and } is still missing" >&2
		exit 1
	fi
	exit 0
fi

if [ "$uid" != 0 ]; then why="not root"; else why="no apt-get"; fi
enable="to run them, install chromium and chromedriver as $chromium and $driver (Debian: apt-get install chromium chromium-driver), or run \`make test\` as root on a system with apt-get"
case "${CI:-}" in
"" | 0 | false)
	echo "chromium: ${need// / and } not found and not installed here ($why): the explorer's browser tests will be skipped; $enable"
	;;
*)
	echo "error: chromium: ${need// / and } not found and not installed here ($why); under CI=${CI} the explorer's browser tests must run: $enable" >&2
	exit 1
	;;
esac

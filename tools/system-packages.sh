#!/usr/bin/env bash
# The Debian packages that xjoint's tests, docs and demo use, in one place.
#   tools/system-packages.sh test   everything `make test` needs (compiler, browser, EGL)
#   tools/system-packages.sh demo   what `make demo` needs: the C compiler; Mesa's EGL if it can be
#                                   installed (MuJoCo's pictures in the report; without it the
#                                   report says why they are left out, and nothing needs root)
#   tools/system-packages.sh guard  what `make bench-guard` needs: valgrind (callgrind counts instructions)
#   tools/system-packages.sh web    what `make vendor` (and so `make wheel`) needs: Node.js and npm,
#                                   to install three.js from web/package-lock.json and bundle it
#   tools/system-packages.sh octave what `make test-matlab` (part of `make test`) and `make matlab`
#                                   need: GNU Octave with mkoctfile, gnuplot and a font for the
#                                   examples' figures (without recommends: about 140 packages,
#                                   360 MB installed, a few minutes)
# Installed with apt-get when missing and run as root; otherwise an error (or, for what the demo
# only renders, a warning) names the packages and the command to install them.
set -euo pipefail

CC_PACKAGES="gcc g++"                                  # the C ABI's examples under the sanitizers
BROWSER_PACKAGES="chromium chromium-driver"            # the report's, the player's and the docs' browser tests
EGL_PACKAGES="libegl1 libegl-mesa0 libgl1-mesa-dri"    # MuJoCo's offscreen renderer without a display
WEB_PACKAGES="nodejs npm"                              # the 3D player's three.js, vendored at build time
# the instruction-count guard (make bench-guard, run by make test)
GUARD_PACKAGES="valgrind"
have_valgrind() { command -v valgrind >/dev/null; }
OCTAVE_PACKAGES="octave liboctave-dev gnuplot-nox fonts-freefont-otf"  # the MEX gateway's tests and examples

have_cc() { command -v gcc >/dev/null && command -v g++ >/dev/null; }
have_browser() { command -v chromium >/dev/null && command -v chromedriver >/dev/null; }
have_egl() { ldconfig -p | grep -q libEGL_mesa; }
have_node() { command -v node >/dev/null && command -v npm >/dev/null; }
have_octave() { command -v octave-cli >/dev/null && command -v mkoctfile >/dev/null && command -v gnuplot >/dev/null; }

updated=""
install() {  # install PACKAGES (what for): as root with apt-get, else return 1 with the command
  local packages=$1 purpose=$2
  if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
    echo "$purpose needs Debian's $packages: sudo apt-get install $packages" >&2
    return 1
  fi
  echo "installing $packages ($purpose)"
  if [ -z "$updated" ]; then apt-get update -qq; updated=1; fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq ${NO_RECOMMENDS:-} $packages >/dev/null || {
    echo "apt-get could not install $packages ($purpose)" >&2; return 1; }
}

need() {  # need CHECK PACKAGES PURPOSE: an error when missing and not installable
  "$1" || install "$2" "$3" || { echo "error: stopping here" >&2; exit 1; }
}

want() {  # want CHECK PACKAGES PURPOSE: a warning when missing and not installable
  "$1" || install "$2" "$3" || echo "warning: going on without them" >&2
}

case "${1:-}" in
  test)
    need have_cc "$CC_PACKAGES" "the C ABI's tests"
    need have_browser "$BROWSER_PACKAGES" "the browser tests of the report, the player and the docs"
    need have_egl "$EGL_PACKAGES" "MuJoCo's offscreen rendering"
    NO_RECOMMENDS=--no-install-recommends need have_octave "$OCTAVE_PACKAGES" "the MATLAB / Octave gateway's tests"
    ;;
  octave)
    NO_RECOMMENDS=--no-install-recommends need have_octave "$OCTAVE_PACKAGES" "the MATLAB / Octave gateway (mkoctfile --mex)"
    ;;
  demo)
    need have_cc "$CC_PACKAGES" "the C ABI's latency measurement"
    want have_egl "$EGL_PACKAGES" "MuJoCo's pictures in the report"
    ;;
  guard)
    need have_valgrind "$GUARD_PACKAGES" "the instruction-count guard (callgrind)"
    ;;
  web)
    need have_node "$WEB_PACKAGES" "the 3D player's three.js (npm ci and esbuild at build time)"
    ;;
  *)
    echo "usage: tools/system-packages.sh test|demo|web|guard|octave" >&2
    exit 2
    ;;
esac

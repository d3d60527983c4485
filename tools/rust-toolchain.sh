#!/usr/bin/env bash
# Makes sure the toolchain that rust-toolchain.toml names is there before cargo runs.
# A machine that has the same release only as its `stable` toolchain gets that one linked under the
# pinned name (no download); otherwise rustup installs it. Anything else is a clear error naming the version and the command to run.
set -euo pipefail
cd "$(dirname "$0")/.."
want=$(sed -n 's/^channel *= *"\(.*\)"/\1/p' rust-toolchain.toml)
[ -n "$want" ] || { echo "error: rust-toolchain.toml names no channel" >&2; exit 1; }
command -v rustup >/dev/null || {
  if command -v rustc >/dev/null && rustc --version | grep -q "^rustc $want "; then exit 0; fi
  echo "error: Rust $want is needed (rust-toolchain.toml) and rustup is not on the PATH: install rustup, or Rust $want" >&2
  exit 1; }
if rustup run "$want" rustc --version >/dev/null 2>&1; then
  missing=""
  for tool in rustfmt cargo-clippy; do rustup run "$want" "$tool" --version >/dev/null 2>&1 || missing="$missing $tool"; done
  [ -z "$missing" ] && exit 0
  rustup component add --toolchain "$want" rustfmt clippy >/dev/null 2>&1 || {
    echo "error: the Rust $want toolchain lacks$missing (rustup component add --toolchain $want rustfmt clippy failed)" >&2; exit 1; }
  exit 0
fi
stable=$(rustup run stable rustc --version 2>/dev/null | awk '{print $2}') || true
if [ "$stable" = "$want" ] && rustup run stable rustfmt --version >/dev/null 2>&1 \
    && rustup run stable cargo-clippy --version >/dev/null 2>&1; then
  # `rustup toolchain link` refuses names of official releases: the link is made as rustup's own
  host=$(rustup run stable rustc -vV | sed -n 's/^host: //p')
  ln -s "$(rustup run stable rustc --print sysroot)" "${RUSTUP_HOME:-$HOME/.rustup}/toolchains/$want-$host"
  echo "linked the installed stable toolchain (Rust $want, with rustfmt and clippy) as $want"
  exit 0
fi
if rustup toolchain install "$want" --profile minimal --component rustfmt,clippy >/dev/null 2>&1; then exit 0; fi
echo "error: Rust $want (rust-toolchain.toml) is not installed and could not be downloaded: run 'rustup toolchain install $want --component rustfmt,clippy'" >&2
exit 1

#!/usr/bin/env bash
# Puts rtklib.h of the installed librtklib1 version into third_party/rtklib/include (ignored by
# git). Does nothing when the header for that version is already there.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dest="$root/third_party/rtklib"
version=$(dpkg-query -W -f='${Version}' librtklib1)
stamp="$dest/VERSION"

if [ -f "$dest/include/rtklib.h" ] && [ "$(cat "$stamp" 2>/dev/null)" = "$version" ]; then
  echo "setup.sh: rtklib.h for librtklib1 $version present"
  exit 0
fi

# Source version: the binary version may carry a binNMU suffix (+b1) that the source lacks.
src_version=${version%+b[0-9]*}
echo "setup.sh: fetching rtklib.h from Debian source package rtklib $src_version"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# deb-src entries built from the machine's own deb entries (same mirror and suites).
srclist="$work/sources.list"
for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] && sed -n 's/^deb \(.*\)$/deb-src \1/p' "$f" >> "$srclist"
done
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  # deb822 stanzas: turn "Types: deb" into deb-src one-liners.
  awk '
    /^Types:/ { types=$0 } /^URIs:/ { uris=$2 } /^Suites:/ { $1=""; suites=$0 }
    /^Components:/ { $1=""; comps=$0 }
    /^$/ { emit() } END { emit() }
    function emit(   n, s, i) {
      if (types ~ /deb/ && uris != "") {
        n = split(suites, s, " ")
        for (i = 1; i <= n; i++) print "deb-src " uris " " s[i] comps
      }
      types=""; uris=""; suites=""; comps=""
    }' "$f" >> "$srclist"
done
if [ ! -s "$srclist" ]; then
  echo "setup.sh: no Debian apt source found to derive a deb-src entry from" >&2
  exit 1
fi

mkdir -p "$work/lists/partial" "$work/cache/archives/partial"
apt_opts=(-o "Dir::Etc::SourceList=$srclist" -o "Dir::Etc::SourceParts=-"
          -o "Dir::State::Lists=$work/lists" -o "Dir::Cache=$work/cache" -q)
# As root, apt drops to _apt for downloads, which cannot write into our private temp folder.
[ "$(id -u)" -eq 0 ] && apt_opts+=(-o "APT::Sandbox::User=root")
apt-get "${apt_opts[@]}" update >/dev/null
(cd "$work" && apt-get "${apt_opts[@]}" source --download-only "rtklib=$src_version" >/dev/null)

orig=$(ls "$work"/rtklib_*.orig.tar.* 2>/dev/null | head -n 1)
if [ -z "$orig" ]; then
  echo "setup.sh: Debian source package rtklib $src_version has no .orig tarball" >&2
  exit 1
fi
member=$(tar -tf "$orig" | grep -E '(^|/)src/rtklib\.h$' | head -n 1)
tar -xf "$orig" -C "$work" "$member"
mkdir -p "$dest/include"
cp "$work/$member" "$dest/include/rtklib.h"
echo "$version" > "$stamp"
echo "setup.sh: rtklib.h installed to third_party/rtklib/include"

#!/usr/bin/env bash
# Installs cpp-httplib 0.18 from Debian's trixie source package, with the patches Debian applies to
# it (CVE-2025-46728, -52887, -53629), into ${HTTPLIB_PREFIX:-/opt/specula/cpp-httplib}.
# Bookworm's libcpp-httplib-dev is 0.11, which reads request heads and chunked bodies without bound.
# The single header is split the way upstream's split.py (and Debian's own library package) does:
# httplib.h with the declarations, httplib.cc with the implementation, which the build compiles
# once (CMakeLists.txt) instead of in every file that includes the header.
#
# apt fetches the source package through the same Debian archive the machine already uses (its
# address is read from the machine's apt sources), with a separate sources list, state and cache
# directory under a temporary folder: the system's own package lists and installed packages stay
# bookworm's. dpkg-source unpacks it and applies Debian's patches. Called by scripts/install-deps.sh; does nothing when that version is installed.
set -euo pipefail

PREFIX=${HTTPLIB_PREFIX:-/opt/specula/cpp-httplib}
SUITE=trixie
PACKAGE=cpp-httplib
WANT_UPSTREAM=0.18  # the series CMakeLists.txt accepts

if [ -f "$PREFIX/httplib.cc" ] && grep -q "CPPHTTPLIB_VERSION \"$WANT_UPSTREAM\." "$PREFIX/httplib.h"; then
  echo "fetch-httplib: $(cat "$PREFIX/debian-version" 2>/dev/null || echo "$WANT_UPSTREAM") present in $PREFIX"
  exit 0
fi

# The Debian archive of this machine's own sources (deb822 .sources files or one-line lists),
# not the security archive.
. "$(dirname "$0")/debian-archive.sh"
URI=$(archive_uri | head -n 1)
[ -n "$URI" ] || { echo "fetch-httplib: no Debian archive found in /etc/apt/sources*" >&2; exit 1; }
KEYRING=/usr/share/keyrings/debian-archive-keyring.gpg
[ -f "$KEYRING" ] || { echo "fetch-httplib: $KEYRING missing (package debian-archive-keyring)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/src"
private_apt "$work/apt" "$SUITE" "$URI" "$KEYRING"
echo "fetch-httplib: $PACKAGE source from $URI $SUITE"
apt-get "${APT_OPTS[@]}" update
(cd "$work/src" && apt-get "${APT_OPTS[@]}" source --download-only "$PACKAGE")
dsc=$(ls "$work"/src/*.dsc)
# apt checked the .dsc against the archive's signed Sources index; dpkg-source checks the
# tarballs against the .dsc (the maintainer's own signature needs debian-keyring, not required).
dpkg-source -x "$dsc" "$work/src/tree" >/dev/null 2>&1
version=$(sed -n 's/^Version: //p' "$dsc")
grep -q "CPPHTTPLIB_VERSION \"$WANT_UPSTREAM\." "$work/src/tree/httplib.h" ||
  { echo "fetch-httplib: $SUITE's $PACKAGE $version is not $WANT_UPSTREAM.x" >&2; exit 1; }

# The split: lines between two border lines are the implementation (without `inline`).
border='// ----------------------------------------------------------------------------'
awk -v border="$border" -v h="$work/httplib.h" -v c="$work/httplib.cc" '
  BEGIN { print "#include \"httplib.h\"" > c; print "namespace httplib {" > c }
  index($0, border) { impl = !impl; next }
  impl { gsub(/inline /, ""); print > c; next }
  { print > h }
  END { print "} // namespace httplib" > c }' "$work/src/tree/httplib.h"
grep -q 'class Server' "$work/httplib.h" && grep -q 'Server::listen' "$work/httplib.cc" ||
  { echo "fetch-httplib: splitting httplib.h failed (its border lines changed?)" >&2; exit 1; }

mkdir -p "$PREFIX"
install -m 644 "$work/httplib.h" "$PREFIX/httplib.h"
install -m 644 "$work/httplib.cc" "$PREFIX/httplib.cc"
install -m 644 "$work/src/tree/LICENSE" "$PREFIX/LICENSE"
ls "$work/src/tree/debian/patches" | grep -v '^series$' >"$PREFIX/debian-patches"
echo "$PACKAGE $version ($SUITE)" >"$PREFIX/debian-version"
echo "fetch-httplib: installed $PACKAGE $version into $PREFIX"

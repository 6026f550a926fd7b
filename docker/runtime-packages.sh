#!/usr/bin/env bash
# Prints the Debian packages an executable needs at run time, one a line, sorted, derived from the
# binary itself: every shared library `ldd` resolves (the whole closure, the loader included) is
# mapped to the package that ships it with `dpkg -S`. Used by docker/Dockerfile's builder stage to
# write the list that the runtime stage installs; fails loudly on a library that is missing or that
# no package owns (so a hand-copied or locally built .so can't slip through unnoticed).
#
#   docker/runtime-packages.sh build/server/specula > runtime-packages.txt
set -euo pipefail

bin=${1:?usage: runtime-packages.sh EXECUTABLE}
[ -x "$bin" ] || { echo "runtime-packages: $bin is not an executable" >&2; exit 1; }

ldd_out=$(ldd "$bin") || { echo "runtime-packages: ldd $bin failed" >&2; exit 1; }
if grep -q 'not found' <<<"$ldd_out"; then
  echo "runtime-packages: unresolved libraries:" >&2
  grep 'not found' <<<"$ldd_out" >&2
  exit 1
fi

# Library paths: "name => /path (addr)" and the loader's bare "/path (addr)"; the vDSO has no file.
mapfile -t libs < <(awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' <<<"$ldd_out" | sort -u)
[ ${#libs[@]} -gt 0 ] || { echo "runtime-packages: ldd listed no libraries for $bin" >&2; exit 1; }

# dpkg knows a file by the path its package ships it under; with merged /usr that may be /lib/...
# or /usr/lib/..., and a soname symlink or its target. Try each spelling.
owner() {
  local lib=$1 real cand out
  real=$(readlink -f "$lib")
  for cand in "$lib" "$real"; do
    for p in "$cand" "${cand#/usr}" "/usr${cand}"; do
      out=$(dpkg-query -S "$p" 2>/dev/null | grep -v '^diversion by' | head -n1) || true
      if [ -n "$out" ]; then
        # "libfoo1:amd64: /usr/lib/..." or "libfoo1: /usr/lib/..." -> "libfoo1"
        out=${out%%: /*}
        echo "${out%%:*}"
        return 0
      fi
    done
  done
  return 1
}

pkgs=()
for lib in "${libs[@]}"; do
  p=$(owner "$lib") || { echo "runtime-packages: no Debian package owns $lib" >&2; exit 1; }
  pkgs+=("$p")
done
printf '%s\n' "${pkgs[@]}" | sort -u

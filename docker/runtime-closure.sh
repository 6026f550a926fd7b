#!/usr/bin/env bash
# Stages the runtime image's system files under OUT, derived from the binaries themselves: every
# shared library `ldd` resolves for them (the whole closure, the loader included), plus the
# libraries that are loaded at run time by name (TBB's allocator), copied as files with their
# soname links, in the layout of a merged-/usr Debian. Nothing else of the packages comes along
# (no Mesa or LLVM that OpenImageIO's package depends on but the binary never loads). Each library
# must belong to a Debian package (a hand-copied .so fails the build); the packages, their versions
# and their copyright files are recorded in the image. Writes OUT/etc/ld.so.cache for the copies.
#
#   docker/runtime-closure.sh OUT EXECUTABLE_OR_LIBRARY...
set -euo pipefail

out=${1:?usage: runtime-closure.sh OUT BINARY...}
shift
[ $# -gt 0 ] || { echo "runtime-closure: no binaries given" >&2; exit 1; }
arch_dir=/usr/lib/x86_64-linux-gnu

# Loaded with dlopen by name, so ldd does not list them.
runtime_loaded=(libtbbmalloc.so.2)
extra=()
for name in "${runtime_loaded[@]}"; do
  path=$(ldconfig -p | awk -v n="$name" '$1 == n && /x86-64/ {print $NF; exit}')
  [ -n "$path" ] || { echo "runtime-closure: $name not found (ldconfig -p)" >&2; exit 1; }
  extra+=("$path")
done

# The closure: each binary's ldd lines "name => /path (addr)" and the loader's "/path (addr)".
libs=()
for bin in "$@" "${extra[@]}"; do
  [ -e "$bin" ] || { echo "runtime-closure: $bin does not exist" >&2; exit 1; }
  listing=$(ldd "$bin") || { echo "runtime-closure: ldd $bin failed" >&2; exit 1; }
  if grep -q 'not found' <<<"$listing"; then
    echo "runtime-closure: unresolved libraries of $bin:" >&2
    grep 'not found' <<<"$listing" >&2
    exit 1
  fi
  mapfile -t -O "${#libs[@]}" libs < <(awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' <<<"$listing")
done
libs+=("${extra[@]}")
mapfile -t libs < <(printf '%s\n' "${libs[@]}" | sort -u)

# The package that ships a file; with merged /usr dpkg may know it as /lib/... or /usr/lib/....
owner() {
  local cand p found
  for cand in "$1" "$(readlink -f "$1")"; do
    for p in "$cand" "${cand#/usr}" "/usr${cand}"; do
      found=$(dpkg-query -S "$p" 2>/dev/null | grep -v '^diversion by' | head -n1) || true
      if [ -n "$found" ]; then
        found=${found%%: /*}
        echo "${found%%:*}"
        return 0
      fi
    done
  done
  return 1
}

mkdir -p "$out$arch_dir" "$out/usr/lib64" "$out/etc" "$out/usr/local/share/specula"
ln -sfn usr/lib "$out/lib"
ln -sfn usr/lib64 "$out/lib64"
pkgs=()
dirs=("$arch_dir")
for lib in "${libs[@]}"; do
  pkg=$(owner "$lib") || { echo "runtime-closure: no Debian package owns $lib" >&2; exit 1; }
  pkgs+=("$pkg")
  real=$(readlink -f "$lib")
  case "$real" in
    /usr/lib/*) ;;
    *) echo "runtime-closure: $real is not under /usr/lib" >&2; exit 1 ;;
  esac
  dir=$(dirname "$real")
  dirs+=("$dir")
  mkdir -p "$out$dir"
  cp -a "$real" "$out$real"
  # The names the loader looks for: the one ldd printed, if it is a link to the file.
  name=$(basename "$lib")
  [ "$name" = "$(basename "$real")" ] || ln -sfn "$(basename "$real")" "$out$dir/$name"
done
# The program interpreter, at the path every binary names (PT_INTERP).
ln -sfn ../lib/x86_64-linux-gnu/ld-linux-x86-64.so.2 "$out/usr/lib64/ld-linux-x86-64.so.2"
[ -e "$out$arch_dir/ld-linux-x86-64.so.2" ] || { echo "runtime-closure: the loader is not in the closure" >&2; exit 1; }

mapfile -t pkgs < <(printf '%s\n' "${pkgs[@]}" | sort -u)
printf '%s\n' "${pkgs[@]}" >"$out/usr/local/share/specula/runtime-packages.txt"
dpkg-query -W -f='${Package}=${Version}\n' "${pkgs[@]}" >"$out/usr/local/share/specula/runtime-packages.versions"
for pkg in "${pkgs[@]}"; do
  if [ -f "/usr/share/doc/$pkg/copyright" ]; then
    mkdir -p "$out/usr/share/doc/$pkg"
    cp "/usr/share/doc/$pkg/copyright" "$out/usr/share/doc/$pkg/copyright"
  fi
done

printf '%s\n' "${dirs[@]}" | sort -u >"$out/etc/ld.so.conf"  # the folders the copies are in
ldconfig -r "$out"
echo "runtime-closure: ${#libs[@]} libraries from ${#pkgs[@]} packages, $(du -sm "$out" | cut -f1) MiB"

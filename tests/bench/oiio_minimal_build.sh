#!/usr/bin/env bash
# What a Specula runtime image would carry if it shipped its own, minimal OpenImageIO instead of
# Debian's package (whose shared-object closure is most of the image, docs/docker.md). This script
# builds OpenImageIO from Debian's own source package with the four formats Specula reads and
# writes (PNG, OpenEXR, JPEG, TIFF) and every other format, optional library and extra off (no
# OpenCV, FFmpeg, GDAL/DCMTK, Ptex, OpenVDB, LibRaw, WebP, HEIF, GIF, OpenJPEG, OpenColorIO,
# Freetype, TBB, Qt/iv, Python bindings, command-line tools, tests or docs), and measures:
#
#   1. the build time: wall-clock seconds and CPU seconds (user + sys of every process the build
#      ran) of `cmake --build` at -j$JOBS (configure and install are timed apart and not included);
#   2. the runtime size: the installed (stripped) libOpenImageIO*.so files plus every shared object
#      `ldd` resolves for them, each file counted once (symlinks resolved), loader included; the
#      same figure for Debian's /usr/lib/x86_64-linux-gnu/libOpenImageIO.so.2.4 when it is
#      installed; and both again without the C/C++ runtime that any C++ binary needs anyway
#      (glibc's libc, libm and loader, libstdc++, libgcc_s);
#   3. that the built library works: a small C++ program, linked against the temporary install,
#      writes a 4x4 float OpenEXR and a 4x4 8-bit PNG, reads them back and compares every value,
#      and prints the format list the library was built with.
#
# The source comes through apt, from the Debian archive this machine already uses (read from its
# apt sources), with a private sources list, package lists and cache in a temporary folder, so the
# system's own lists and dpkg database are neither read for it nor locked; dpkg-source unpacks the
# package and applies Debian's patches (the same approach as scripts/fetch-httplib.sh).
# The build dependencies (-dev packages of the four formats, Boost, fmt, robin-map, the toolchain)
# are installed system-wide with apt-get when missing, which needs root. Everything else, source,
# build tree and install prefix, lives in one temporary folder under ${TMPDIR:-/var/tmp} that is
# removed at exit (KEEP=1 keeps it). Run as root on Debian 12, on an otherwise idle machine:
#
#   tests/bench/oiio_minimal_build.sh
#
# The build is about 1,300 CPU seconds (OpenImageIO 2.5.18, gcc 12), so 11 minutes or more of wall
# time on 2 idle cores. It prints, among others:
#
#   oiio-minimal: build wall N s, cpu M s
#   oiio-minimal: runtime closure N MiB (Debian's package: M MiB)
#
# Environment: JOBS (default: nproc); OIIO_SUITE (default bookworm, whose openimageio is 2.4.x;
# another suite's package is built as it is, on this machine's libraries); OIIO_UNPATCHED_OK=1 lets
# the run go on when the archive serves the upstream (orig) tarball but not the .dsc or Debian's
# patch tarball: the tarball's SHA-256 is still checked against the suite's signed Sources index,
# it is unpacked without Debian's patches, and the output says so; KEEP=1.
set -euo pipefail

SUITE=${OIIO_SUITE:-bookworm}
PACKAGE=openimageio
JOBS=${JOBS:-$(nproc)}
DEBIAN_LIB=/usr/lib/x86_64-linux-gnu/libOpenImageIO.so.2.4
KEYRING=/usr/share/keyrings/debian-archive-keyring.gpg

say() { echo "oiio-minimal: $*"; }
die() { echo "oiio-minimal: $*" >&2; exit 1; }

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"

# --------------------------------------------------------------------------------------------------
# Build dependencies. CMake insists on Boost (thread; filesystem only without std::filesystem),
# zlib, libtiff, OpenEXR with Imath, libjpeg, fmt and robin-map; libpng is optional to CMake and
# made required below. Only the missing ones are installed.
DEPS=(
  build-essential cmake ninja-build pkg-config dpkg-dev xz-utils ca-certificates
  libopenexr-dev libimath-dev libpng-dev libjpeg-dev libtiff-dev zlib1g-dev
  libboost-dev libboost-thread-dev libboost-filesystem-dev libfmt-dev robin-map-dev
)
missing=()
for p in "${DEPS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
[ -f "$KEYRING" ] || die "$KEYRING missing (package debian-archive-keyring)"

work=$(mktemp -d "${TMPDIR:-/var/tmp}/oiio-minimal.XXXXXX")
cleanup() {
  cd /
  if [ "${KEEP:-0}" = 1 ]; then echo "oiio-minimal: kept $work" >&2; else rm -rf "$work"; fi
}
trap cleanup EXIT

# --------------------------------------------------------------------------------------------------
# The source package, through apt with private state (see the header).
. "$(dirname "$0")/../../scripts/debian-archive.sh"
URI=$(archive_uri | head -n 1)
[ -n "$URI" ] || die "no Debian archive found in /etc/apt/sources*"

mkdir -p "$work/src"
private_apt "$work/apt" "$SUITE" "$URI" "$KEYRING"
say "$PACKAGE source from $URI $SUITE"
apt-get "${APT_OPTS[@]}" update
cd "$work/src"
# Each line: 'URI' FILE SIZE SHA256:HASH, hashes from the suite's signed Sources index.
apt-get "${APT_OPTS[@]}" source --print-uris "$PACKAGE" | awk '/^'\''/ {print $2, $4}' >"$work/files"
[ -s "$work/files" ] || die "$SUITE has no source package $PACKAGE"
fetched=1
apt-get "${APT_OPTS[@]}" source --download-only "$PACKAGE" || fetched=0
absent=()
while read -r name hash; do
  if [ -f "$name" ]; then
    echo "${hash#SHA256:}  $name" | sha256sum -c --quiet - || die "$name does not match the Sources index"
  else
    absent+=("$name")
  fi
done <"$work/files"
dsc=$(awk '$1 ~ /\.dsc$/ {print $1}' "$work/files")
orig=$(awk '$1 ~ /\.orig\.tar\./ {print $1}' "$work/files")
version=${dsc#"${PACKAGE}_"}; version=${version%.dsc}
if [ "$fetched" = 1 ]; then
  # dpkg-source checks the tarballs against the .dsc and applies Debian's patches.
  dpkg-source -x "$dsc" "$work/src/tree" >/dev/null
  patches="with Debian's patches"
elif [ "${OIIO_UNPATCHED_OK:-0}" = 1 ] && [ -n "$orig" ] && [ -f "$orig" ]; then
  mkdir "$work/src/tree"
  tar -xf "$orig" -C "$work/src/tree" --strip-components=1
  patches="upstream tarball only, Debian's patches not applied (the archive did not serve ${absent[*]})"
else
  die "could not fetch $PACKAGE $version from $SUITE: not served: ${absent[*]:-?} (OIIO_UNPATCHED_OK=1 builds the orig tarball alone when that one came)"
fi
tree=$work/src/tree
upstream=$(grep -oE 'OpenImageIO(_VERSION +"| +VERSION +)[0-9][0-9.]*' "$tree/CMakeLists.txt" | head -n 1 \
           | grep -oE '[0-9][0-9.]*$') || upstream=unknown
if [ "$SUITE" = bookworm ]; then
  case "$upstream" in 2.4.*) ;; *) die "bookworm's $PACKAGE is $upstream, not 2.4.x" ;; esac
fi
say "source: $PACKAGE $version ($SUITE), OpenImageIO $upstream, $patches"

# --------------------------------------------------------------------------------------------------
# Configure. OpenImageIO's CMake disables a format plugin with ENABLE_<dir name>=OFF and an
# optional library with USE_<name>=OFF; nothing may be downloaded (BUILD_MISSING_*=OFF).
off_formats=(bmp cineon dds dicom dpx ffmpeg fits gif hdr heif ico iff jpeg2000 null openvdb pnm psd
             ptex r3d raw rla sgi softimage targa term webp zfile)
off_libs=(OpenCV FFmpeg DCMTK GDAL Ptex OpenVDB LibRaw WebP Libheif GIF OpenJPEG OpenColorIO
          Freetype TBB Qt Qt5 Qt6 OpenGL Nuke R3DSDK BZip2 Python pybind11 libuhdr JXL)
CMAKE_OPTS=(
  -DCMAKE_BUILD_TYPE=Release
  -DCMAKE_INSTALL_PREFIX="$work/prefix"
  -DCMAKE_CXX_STANDARD=17          # std::filesystem: no Boost.Filesystem
  -DOIIO_BUILD_TOOLS=OFF -DOIIO_BUILD_TESTS=OFF -DBUILD_TESTING=OFF
  -DBUILD_DOCS=OFF -DINSTALL_DOCS=OFF -DINSTALL_FONTS=OFF
  -DUSE_PYTHON=OFF -DUSE_QT=OFF -DUSE_CCACHE=OFF -DSTOP_ON_WARNING=OFF
  -DEMBEDPLUGINS=ON -DUSE_EXTERNAL_PUGIXML=OFF
  -DBUILD_MISSING_DEPS=OFF -DBUILD_MISSING_FMT=OFF -DBUILD_MISSING_ROBINMAP=OFF
  -DREQUIRED_DEPS="PNG;ZLIB;TIFF;OpenEXR"
)
for f in "${off_formats[@]}"; do CMAKE_OPTS+=("-DENABLE_$f=OFF"); done
for l in "${off_libs[@]}"; do CMAKE_OPTS+=("-DUSE_$l=OFF"); done
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
say "cmake ${CMAKE_OPTS[*]}"

TIMEFORMAT='%R %U %S'
{ time cmake -S "$tree" -B "$work/build" "${generator[@]}" "${CMAKE_OPTS[@]}" >"$work/configure.log" 2>&1; } \
  2>"$work/configure.time" || { tail -n 40 "$work/configure.log" >&2; die "configure failed"; }
grep -E 'Disabling|Found|Not using|Using internal|Building with C\+\+' "$work/configure.log" \
  | sed 's/\x1b\[[0-9;]*m//g; s/^-- */  /' || true
if grep -qE 'Found (OpenCV|FFmpeg|DCMTK|Ptex|OpenVDB|LibRaw|WebP|Libheif|GIF|OpenJPEG|OpenColorIO|Freetype|TBB) ' "$work/configure.log"; then
  die "an optional library was enabled after all (see above)"
fi

# Build (timed: wall, and user + sys of every process it ran).
say "building with $JOBS jobs"
{ time cmake --build "$work/build" --parallel "$JOBS" >"$work/build.log" 2>&1; } \
  2>"$work/build.time" || { tail -n 40 "$work/build.log" >&2; die "build failed"; }
read -r cfg_wall _ _ <"$work/configure.time"
read -r wall user sys <"$work/build.time"
cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN {printf "%.0f", u + s}')
say "configure wall $(printf '%.0f' "$cfg_wall") s; $(grep -c '^\[' "$work/build.log" || true) build steps"
say "build wall $(printf '%.0f' "$wall") s, cpu $cpu s (user $(printf '%.0f' "$user") s, sys $(printf '%.0f' "$sys") s, -j$JOBS, $(nproc) cores)"

cmake --install "$work/build" --strip >"$work/install.log" 2>&1 || { tail -n 20 "$work/install.log" >&2; die "install failed"; }
libdir=$work/prefix/lib
[ -d "$libdir" ] || libdir=$(dirname "$(find "$work/prefix" -name 'libOpenImageIO.so' | head -n 1)")
lib=$libdir/libOpenImageIO.so
[ -e "$lib" ] || die "no libOpenImageIO.so installed under $work/prefix"

# --------------------------------------------------------------------------------------------------
# Runtime closure: the given libraries and everything ldd resolves for them, each real file once.
# Prints: total bytes, bytes without the C/C++ runtime, file count. LIBPATH (may be empty) is the
# LD_LIBRARY_PATH for ldd.
closure() {
  local libpath=$1 f listing
  shift
  { for f in "$@"; do
      echo "$f"
      listing=$(LD_LIBRARY_PATH="$libpath" ldd "$f") || die "ldd $f failed"
      ! grep -q 'not found' <<<"$listing" || { grep 'not found' <<<"$listing" >&2; die "unresolved libraries of $f"; }
      awk '$2 == "=>" && $3 ~ /^\// {print $3} $1 ~ /^\// {print $1}' <<<"$listing"
    done
  } | xargs -r readlink -f | sort -u | while read -r f; do
    printf '%s %s\n' "$(stat -c %s "$f")" "$(basename "$f")"
  done | awk '{ all += $1; n++
                if ($2 !~ /^(libc\.so|libm\.so|ld-linux|libstdc\+\+\.so|libgcc_s\.so)/) rest += $1 }
              END { printf "%d %d %d\n", all, rest, n }'
}
mib() { awk -v b="$1" 'BEGIN {printf "%.1f", b / 1048576}'; }

built_libs=()
for f in "$libdir"/libOpenImageIO*.so.*; do [ -L "$f" ] || built_libs+=("$f"); done
LD_LIBRARY_PATH="$libdir" ldd "$lib" | grep -q "OpenImageIO_Util.* => $libdir/" \
  || die "ldd does not resolve libOpenImageIO_Util from the temporary install"
say "built libraries: $(for f in "${built_libs[@]}"; do printf '%s (%s MiB) ' "$(basename "$f")" "$(mib "$(stat -c %s "$f")")"; done)"
say "linked: $(LD_LIBRARY_PATH="$libdir" ldd "$lib" | awk '$2 == "=>" {print $1}' | sed 's/\.so.*//' | sort -u | tr '\n' ' ')"
res=$(closure "$libdir" "${built_libs[@]}")
read -r b_all b_rest b_n <<<"$res"
if [ -e "$DEBIAN_LIB" ]; then
  res=$(closure "" "$(readlink -f "$DEBIAN_LIB")")
  read -r d_all d_rest d_n <<<"$res"
  deb_pkg=$(dpkg-query -S "$(readlink -f "$DEBIAN_LIB")" 2>/dev/null | head -n 1 | cut -d: -f1) || deb_pkg=""
  deb_ver=$(dpkg-query -W -f='${Version}' "$deb_pkg" 2>/dev/null) || deb_ver=""
  debian_total="$(mib "$d_all") MiB"
  say "Debian's $deb_pkg $deb_ver: $d_n files, $(mib "$d_all") MiB; $(mib "$d_rest") MiB beyond libc/libm/ld.so/libstdc++/libgcc_s"
else
  debian_total="not installed"
fi
say "minimal build: $b_n files, $(mib "$b_all") MiB; $(mib "$b_rest") MiB beyond libc/libm/ld.so/libstdc++/libgcc_s"
say "runtime closure $(mib "$b_all") MiB (Debian's package: $debian_total)"

# --------------------------------------------------------------------------------------------------
# Round trip through the built library.
cat >"$work/roundtrip.cpp" <<'EOF'
#include <OpenImageIO/imageio.h>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

bool write_image(const std::string& path, const OIIO::ImageSpec& spec, const void* pixels) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out || !out->open(path, spec) || !out->write_image(spec.format, pixels)) {
    std::fprintf(stderr, "write %s: %s\n", path.c_str(), out ? out->geterror().c_str() : OIIO::geterror().c_str());
    return false;
  }
  return out->close();
}

bool read_image(const std::string& path, OIIO::TypeDesc type, std::vector<unsigned char>& pixels,
                OIIO::ImageSpec& spec, std::string& format) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::fprintf(stderr, "open %s: %s\n", path.c_str(), OIIO::geterror().c_str());
    return false;
  }
  spec = in->spec();
  format = in->format_name();
  pixels.resize(size_t(spec.width) * spec.height * spec.nchannels * type.size());
  if (!in->read_image(0, 0, 0, spec.nchannels, type, pixels.data())) {
    std::fprintf(stderr, "read %s: %s\n", path.c_str(), in->geterror().c_str());
    return false;
  }
  return in->close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string dir = argv[1];
  std::printf("library %d (headers %s), formats: %s\n", OIIO::openimageio_version(), OIIO_VERSION_STRING,
              OIIO::get_string_attribute("format_list").c_str());
  int failures = 0;

  // 4x4 RGBA float: values outside [0, 1], negatives and fractions a half would round.
  const int w = 4, h = 4;
  std::vector<float> exr(w * h * 4);
  for (size_t i = 0; i < exr.size(); ++i) exr[i] = (float(i) - 20.0f) * 0.3337f + (i % 3 ? 0.0f : 100.5f);
  OIIO::ImageSpec exr_spec(w, h, 4, OIIO::TypeDesc::FLOAT);
  exr_spec.attribute("compression", "zip");
  std::vector<unsigned char> back;
  OIIO::ImageSpec got;
  std::string format;
  if (write_image(dir + "/t.exr", exr_spec, exr.data()) &&
      read_image(dir + "/t.exr", OIIO::TypeDesc::FLOAT, back, got, format)) {
    bool same = got.width == w && got.height == h && got.nchannels == 4 &&
                got.format == OIIO::TypeDesc::FLOAT && format == "openexr" &&
                std::memcmp(back.data(), exr.data(), exr.size() * sizeof(float)) == 0;
    std::printf("exr: %s (%dx%d, %d channels, %s, %s)\n", same ? "identical" : "DIFFERENT", got.width,
                got.height, got.nchannels, got.format.c_str(), format.c_str());
    failures += !same;
  } else {
    ++failures;
  }

  // 4x4 RGB 8-bit.
  std::vector<unsigned char> png(w * h * 3);
  for (size_t i = 0; i < png.size(); ++i) png[i] = (unsigned char)(i * 37 + 11);
  OIIO::ImageSpec png_spec(w, h, 3, OIIO::TypeDesc::UINT8);
  if (write_image(dir + "/t.png", png_spec, png.data()) &&
      read_image(dir + "/t.png", OIIO::TypeDesc::UINT8, back, got, format)) {
    bool same = got.width == w && got.height == h && got.nchannels == 3 &&
                got.format == OIIO::TypeDesc::UINT8 && format == "png" &&
                std::memcmp(back.data(), png.data(), png.size()) == 0;
    std::printf("png: %s (%dx%d, %d channels, %s, %s)\n", same ? "identical" : "DIFFERENT", got.width,
                got.height, got.nchannels, got.format.c_str(), format.c_str());
    failures += !same;
  } else {
    ++failures;
  }
  return failures == 0 ? 0 : 1;
}
EOF
c++ -std=c++17 -O1 -I"$work/prefix/include" "$work/roundtrip.cpp" -o "$work/roundtrip" \
  -L"$libdir" -lOpenImageIO -lOpenImageIO_Util -Wl,-rpath,"$libdir" 2>"$work/roundtrip.log" \
  || { cat "$work/roundtrip.log" >&2; die "the round-trip program does not compile"; }
ldd "$work/roundtrip" | grep -q "libOpenImageIO\.so.* => $libdir/" || die "the round-trip program does not load the built library"
if "$work/roundtrip" "$work" | sed 's/^/oiio-minimal: round trip: /'; then
  say "round trip: PNG and EXR read back identical"
else
  die "round trip failed"
fi

# Sourced, not run, by the scripts that fetch Debian source packages with a private apt state
# (scripts/fetch-httplib.sh, tests/bench/oiio_minimal_build.sh):
#   archive_uri prints the URI of the Debian archive this machine's apt uses (deb822 .sources files
#     first, then one-line lists), never the security archive;
#   private_apt DIR SUITE URI KEYRING writes a deb-src source for SUITE under DIR and sets APT_OPTS
#     (an array) to a sources list, state and cache of DIR's own, so that `apt-get "${APT_OPTS[@]}"`
#     leaves the system's package lists and installed packages as they are.
archive_uri() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk 'BEGIN{IGNORECASE=1} /^URIs:/{u=$2} /^Suites:/{s=$0} /^$/{if (u!="" && s !~ /security/) {print u; exit} u=""; s=""}
         END{if (u!="" && s !~ /security/) print u}' "$f"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    awk '$1=="deb" && $0 !~ /security/ {for (i=2;i<=NF;i++) if ($i ~ /^(https?|file):/) {print $i; exit}}' "$f"
  done
}

private_apt() {
  local dir=$1 suite=$2 uri=$3 keyring=$4
  mkdir -p "$dir/sources.d" "$dir/lists/partial" "$dir/cache/archives/partial"
  printf 'Types: deb-src\nURIs: %s\nSuites: %s\nComponents: main\nSigned-By: %s\n' "$uri" "$suite" "$keyring" \
    >"$dir/sources.d/$suite.sources"
  APT_OPTS=(
    -o Dir::Etc::SourceList=/dev/null -o Dir::Etc::SourceParts="$dir/sources.d"
    -o Dir::State::Lists="$dir/lists" -o Dir::Cache="$dir/cache" -o Dir::State::Status=/dev/null
    -o APT::Sandbox::User=root -qq
  )
}

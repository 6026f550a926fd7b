# Sourced, not run: archive_uri prints the URI of the Debian archive this machine's apt uses (deb822
# .sources files first, then one-line lists), never the security archive. Used by the scripts that
# fetch Debian source packages with a private apt state (scripts/fetch-httplib.sh,
# tests/bench/oiio_minimal_build.sh).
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

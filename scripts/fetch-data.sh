#!/usr/bin/env bash
# Fetches one real data set pinned in datasets/real.sha256 into data/<target>/, keeping each
# file's OWNER/REPO/COMMIT/PATH. Copies from SEMAP_DATA_MIRROR (default ../shared/data/mirror
# beside the checkout, when it exists), else downloads from the origin; every file's SHA-256
# is checked, and a mismatch is an error naming the file. Nothing fetched is committed.
# Usage: scripts/fetch-data.sh TARGET
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
target=${1:?usage: fetch-data.sh TARGET}
pins="$root/datasets/real.sha256"
mirror=${SEMAP_DATA_MIRROR:-}
if [[ -z "$mirror" && -d "$root/../shared/data/mirror" ]]; then mirror="$root/../shared/data/mirror"; fi

lines=$(awk -v t="$target" '$1 == t { print $2 " " $3 }' "$pins")
if [[ -z "$lines" ]]; then
  echo "fetch-data: unknown data set '$target' (see datasets/real.sha256)" >&2
  exit 2
fi
out="$root/data/$target"
while read -r sum path; do
  dest="$out/$path"
  if [[ -f "$dest" ]] && echo "$sum  $dest" | sha256sum --check --status; then continue; fi
  mkdir -p "$(dirname "$dest")"
  tmp="$dest.part"
  if [[ -n "$mirror" && -f "$mirror/$path" ]]; then
    cp "$mirror/$path" "$tmp"
  else
    curl --fail --silent --show-error --location --max-time 300 -o "$tmp" "https://raw.githubusercontent.com/$path"
  fi
  if ! echo "$sum  $tmp" | sha256sum --check --status; then
    rm -f "$tmp"
    echo "fetch-data: $path: SHA-256 mismatch (expected $sum)" >&2
    exit 2
  fi
  mv "$tmp" "$dest"
done <<< "$lines"
echo "fetch-data: $target ready in data/$target ($(wc -l <<< "$lines") files)"

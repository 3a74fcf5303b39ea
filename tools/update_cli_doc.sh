#!/usr/bin/env bash
# update_cli_doc.sh [BUILD] [DOC]: refreshes the `--help` blocks of docs/cli.md from the program.
# A block is the fenced text after a line "<!-- help: veggie CMD -->"; it is replaced by what
# `BUILD/veggie CMD --help` prints now, so the defaults in the reference are the program's own.
set -euo pipefail
build=${1:-build}
doc=${2:-docs/cli.md}
veggie="$build/veggie"
[ -x "$veggie" ] || { echo "update_cli_doc.sh: $veggie: not built" >&2; exit 1; }
tmp="$doc.tmp.$$"
trap 'rm -f "$tmp"' EXIT
skip=0
while IFS= read -r line || [ -n "$line" ]; do
    if [ $skip -eq 1 ]; then
        # drop the old fenced block: its opening fence, body and closing fence
        if [[ $line == '```' ]]; then fences=$((fences + 1)); [ $fences -eq 2 ] && skip=0; fi
        continue
    fi
    printf '%s\n' "$line"
    if [[ $line =~ ^\<!--\ help:\ veggie\ ?([a-z]*)\ --\>$ ]]; then
        cmd=${BASH_REMATCH[1]}
        echo '```'
        if [ -n "$cmd" ]; then "$veggie" "$cmd" --help; else "$veggie" --help; fi
        echo '```'
        skip=1; fences=0
    fi
done <"$doc" >"$tmp"
mv "$tmp" "$doc"
trap - EXIT

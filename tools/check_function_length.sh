#!/usr/bin/env bash
# check_function_length.sh [MAX] [SRC]: lists the functions of SRC longer than MAX lines (default 80),
# counted from the line that opens the body to its closing brace at column 0. The compositing and
# loss kernels are exempt (their loops are kept whole for the vectoriser; see docs/method.md);
# CLI commands have their own limit (MAX_CMD, 150). Exits 1 when any is found.
set -euo pipefail
max=${1:-80}
src=${2:-src}
max_cmd=${MAX_CMD:-150}
exempt='splat/raster_composite_|splat/raster_reference|splat/project_'
awk -v max="$max" -v max_cmd="$max_cmd" -v exempt="$exempt" '
    FNR == 1 { depth = 0; start = 0 }
    depth == 0 && /^[A-Za-z_]/ { head = $0 }
    {
        line = $0
        gsub(/"([^"\\]|\\.)*"/, "", line); gsub(/\x27([^\x27\\]|\\.)*\x27/, "", line); sub(/\/\/.*/, "", line)
        opens = gsub(/\{/, "{", line); closes = gsub(/\}/, "}", line)
        if (depth == 0 && opens > closes && head ~ /\(/ && head !~ /(=|^typedef|^struct|^enum|^union)/) { start = FNR; name = head }
        depth += opens - closes
        if (depth == 0 && start) {
            n = FNR - start + 1
            limit = (FILENAME ~ /\/cli\/cmd_/) ? max_cmd : max
            if (n > limit && FILENAME !~ exempt) { sub(/\(.*/, "", name); printf "%s:%d: %s: %d lines (limit %d)\n", FILENAME, start, name, n, limit; bad = 1 }
            start = 0
        }
    }
    END { exit bad }
' "$src"/*/*.c && echo "functions: none over $max lines ($max_cmd in CLI commands): ok"

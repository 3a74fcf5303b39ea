#!/usr/bin/env bash
# check_layers.sh [SRC]: the source folders form a one-way stack. Each folder may include only the
# folders below it in LAYERS (bottom first); an include that runs sideways or up the stack is
# printed with its file and line, and the script exits 1.
set -euo pipefail
src=${1:-src}
LAYERS=(core data capture splat veggie train world render export report demo pipeline view cli)
declare -A rank
for i in "${!LAYERS[@]}"; do rank[${LAYERS[$i]}]=$i; done
bad=0
for dir in "$src"/*/; do
    from=$(basename "$dir")
    if [ -z "${rank[$from]+x}" ]; then
        echo "$dir: folder not in the layer table (tools/check_layers.sh)"; bad=1; continue
    fi
    while IFS=: read -r file line text; do
        to=$(sed -E 's/^[[:space:]]*#[[:space:]]*include[[:space:]]+"([^/"]+)\/.*/\1/' <<<"$text")
        [ "$to" = "$from" ] && continue
        if [ -z "${rank[$to]+x}" ]; then
            echo "$file:$line: includes \"$to/...\", a folder not in the layer table"; bad=1
        elif [ "${rank[$to]}" -ge "${rank[$from]}" ]; then
            echo "$file:$line: $from includes $to, which is not below it"; bad=1
        fi
    done < <(grep -HnE '^[[:space:]]*#[[:space:]]*include[[:space:]]+"[^/"]+/' "$dir"*.[ch] || true)
done
[ $bad -eq 0 ] && echo "layers: ${LAYERS[*]} (each includes only those before it): ok"
exit $bad

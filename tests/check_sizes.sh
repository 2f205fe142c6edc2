#!/usr/bin/env bash
# The house's sizes (src/): no source file over 600 lines and no function over 120 lines, except
# the schema tables named below; prints the share of the source lines in src/app. Exits non-zero,
# naming each file or function over its limit. A function is counted from its first line at
# column 0 (the house style puts every namespace-scope definition there) to its closing brace at
# column 0. Run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
max_file=600 max_function=120
# Key tables, one entry a few lines: long by nature, not by logic (no file needs the exception now).
table_files=''
table_functions='build_schema event_keys'
status=0
files=$(find src -name '*.cpp' -o -name '*.h' | sort)
total=$(cat $files | wc -l)
app=$(cat $(printf '%s\n' $files | grep '^src/app/') | wc -l)
echo "src: $total lines, src/app: $app ($((100 * app / total)) %)"
for f in $files; do
  n=$(wc -l <"$f")
  if [ "$n" -gt "$max_file" ] && ! grep -qw -- "$f" <<<"$table_files"; then
    echo "$f: $n lines (at most $max_file)"
    status=1
  fi
done
long=$(awk -v max="$max_function" '
  FNR == 1 { start = 0 }
  start == 0 && /^[A-Za-z_].*\(/ && !/^(namespace|struct|class|enum|using|template|typedef)/ && !/;[[:space:]]*$/ {
    start = FNR; head = $0; next_open = 1
  }
  start > 0 && next_open && /\{[[:space:]]*$/ { next_open = 0; next }
  start > 0 && next_open && (/;[[:space:]]*$/ || FNR > start + 8) { start = 0; next_open = 0; next }
  start > 0 && !next_open && /^\}/ {
    if (FNR - start + 1 > max) printf "%s:%d: %d lines: %s\n", FILENAME, start, FNR - start + 1, substr(head, 1, 90)
    start = 0
  }' $files)
while IFS= read -r line; do
  [ -z "$line" ] && continue
  name=$(sed -E 's/^[^:]*:[0-9]+: [0-9]+ lines: //; s/\(.*//; s/.*[ :*&]//' <<<"$line")
  if grep -qw -- "$name" <<<"$table_functions"; then continue; fi
  echo "$line (at most $max_function)"
  status=1
done <<<"$long"
[ "$status" -eq 0 ] && echo "no file over $max_file lines, no function over $max_function lines (schema tables aside)"
exit $status

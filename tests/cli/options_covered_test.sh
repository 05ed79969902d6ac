#!/usr/bin/env bash
# Every option of every command is passed by at least one test (issue 14, item 6): reads
# `forcescape-cv <command> --help` for each command of cli/main.cpp's table (kCommands)
# and fails on an option (--name) that no file under tests/ spells out.
# Usage: options_covered_test.sh FORCESCAPE_CV MAIN_CPP TESTS_DIR
set -u
exe="$1" main="$2" tests="$3"
fail=0 n_cmd=0 n_opt=0
commands=$(grep -oE '^ *\{"[a-z-]+", ("[a-z-]+"|nullptr),' "$main" |
  sed -E 's/^ *\{"([a-z-]+)", ("([a-z-]+)"|nullptr),/\1 \3/')
[ -n "$commands" ] || { echo "no commands found in $main (kCommands)"; exit 1; }
while read -r cmd sub; do
  n_cmd=$((n_cmd + 1))
  # shellcheck disable=SC2086
  help=$("$exe" $cmd $sub --help 2>&1) || { echo "FAIL: forcescape $cmd $sub --help exits non-zero"; fail=1; continue; }
  for opt in $(grep -oE -- '--[a-z][a-z0-9-]*' <<<"$help" | sort -u); do
    [ "$opt" = --help ] && continue
    n_opt=$((n_opt + 1))
    if ! grep -rqE --exclude="$(basename "$0")" -- "$opt([^a-z0-9-]|\$)" "$tests"; then
      echo "FAIL: forcescape $cmd${sub:+ $sub} $opt: no test under tests/ passes it"
      fail=1
    fi
  done
done <<<"$commands"
echo "$n_cmd commands, $n_opt options read from --help; $([ $fail = 0 ] && echo all covered || echo some not covered)"
exit $fail

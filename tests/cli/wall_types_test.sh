#!/bin/bash
# Issue 14.9: `diagram dem` / `series dem` with --wall-types or --wall-ids but without
# --exclude-walls wrote the same diagram as without them (marking walls matters only to
# --exclude-walls there) and exited 0. Refused with one line naming the option; with
# --exclude-walls the wall's contact is left out (the diagram changes).
# usage: wall_types_test.sh FORCESCAPE
set -u
exe=$1
dir=$(mktemp -d "${TMPDIR:-/tmp}/forcescape_wall_types.XXXXXX")
trap 'rm -rf "$dir"' EXIT
fail=0
check() { if eval "$2"; then echo "ok   $1"; else echo "FAIL $1"; fail=1; fi; }
cat > "$dir/p.dump" <<'D'
ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS pp pp pp
0 10
0 10
-0.5 0.5
ITEM: ATOMS id type x y z radius
1 1 1 1 0 0.5
2 1 2 1 0 0.5
3 3 3 1 0 0.5
D
cat > "$dir/c.dump" <<'D'
ITEM: TIMESTEP
0
ITEM: NUMBER OF ENTRIES
2
ITEM: BOX BOUNDS pp pp pp
0 10
0 10
-0.5 0.5
ITEM: ENTRIES c_1[1] c_1[2] c_1[3]
1 2 5.0
2 3 7.0
D
src=(--atoms "$dir/p.dump" --contacts "$dir/c.dump" --columns id1=1,id2=2,fn=3)
for cmd in "diagram dem --frame 0 --out $dir/d.csv" "series dem --out $dir/s.csv"; do
  for opt in "--wall-types 3" "--wall-ids 3"; do
    # shellcheck disable=SC2086
    "$exe" $cmd "${src[@]}" $opt > /dev/null 2> "$dir/err"
    rc=$?
    name=${opt%% *}
    check "$cmd $opt without --exclude-walls: exit 2" "[ $rc -eq 2 ]"
    check "$cmd $opt: one line naming $name" \
      "[ \$(wc -l < '$dir/err') -eq 1 ] && grep -q -- '$name changes nothing without --exclude-walls' '$dir/err'"
  done
done
"$exe" diagram dem --frame 0 "${src[@]}" --out "$dir/all.csv" 2> /dev/null
"$exe" diagram dem --frame 0 "${src[@]}" --wall-types 3 --exclude-walls --out "$dir/nowall.csv" 2> /dev/null
check "--wall-types 3 --exclude-walls leaves out the wall's contact (7 -> 5)" \
  "grep -q '^0,7,0,1' '$dir/all.csv' && grep -q '^0,5,0,1' '$dir/nowall.csv'"
exit $fail

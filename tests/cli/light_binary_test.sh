#!/bin/bash
# The light/full split of the front end (docs/cli.md), checked from outside:
#  1. the light `forcescape` does not link OpenCV, GDAL, ffmpeg or HDF5: neither in its
#     own ELF NEEDED entries (readelf -d) nor anywhere in what the loader maps (ldd);
#  2. an image command given to the light binary (which execv()s forcescape-cv) gives
#     the same stdout, stderr, output files and exit code as the full binary itself;
#  3. without forcescape-cv next to it, the light binary still runs the graph commands
#     and fails an image command with one line on stderr naming forcescape-cv.
# usage: light_binary_test.sh LIGHT_EXE FULL_EXE FRAME.png
set -u
light=$(realpath "$1") full=$(realpath "$2") frame=$(realpath "$3")
fail=0
bad() { echo "FAIL: $*" >&2; fail=1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/forcescape_light_test.XXXXXX")
trap 'rm -rf "$work"' EXIT

heavy='opencv|gdal|avcodec|avformat|hdf5'

# 1. Libraries.
if command -v readelf >/dev/null; then
  needed=$(readelf -d "$light" | grep NEEDED)
  [ -n "$needed" ] || bad "readelf -d $light shows no NEEDED entries"
  if grep -Eiq "$heavy" <<<"$needed"; then
    bad "light binary NEEDS a heavy library:"; grep -Ei "$heavy" <<<"$needed" >&2
  fi
fi
libs=$(ldd "$light") || bad "ldd $light failed"
if grep -Eiq "$heavy" <<<"$libs"; then
  bad "light binary loads a heavy library:"; grep -Ei "$heavy" <<<"$libs" >&2
fi
echo "light binary: $(wc -l <<<"$libs") entries in ldd; full binary: $(ldd "$full" | wc -l)"
# The full binary is the one with OpenCV (else the test above proves nothing).
ldd "$full" | grep -q opencv || bad "full binary $full does not link OpenCV"

# 2. Same bytes through both. run NAME ARGS...: runs ARGS with the light and with the
# full binary in fresh folders and compares exit code, stdout, stderr and files made.
run() {
  local name=$1; shift
  local exe rc
  for exe in light full; do
    mkdir -p "$work/$name/$exe"
    local bin=$light; [ $exe = full ] && bin=$full
    (cd "$work/$name/$exe" && "$bin" "$@" >stdout 2>stderr; echo $? >rc)
  done
  if ! diff -r "$work/$name/light" "$work/$name/full" >/dev/null; then
    bad "$name: light and full binaries differ ($*)"
    diff -r "$work/$name/light" "$work/$name/full" | head -20 >&2
  fi
  echo "$name: exit $(cat "$work/$name/light/rc"), $(wc -c <"$work/$name/light/stdout") bytes stdout"
}
run image_stdout diagram image "$frame"
run image_out diagram image "$frame" --dims 0 --connectivity 4 --summary --out d.csv
run image_missing diagram image no_such.png
run image_usage diagram image
run image_help diagram image --help
run preprocess preprocess "$frame" out.png --threshold 80 --close-radius 1
run preprocess_bad preprocess "$frame" out.png --threshold x
run series_help series images --help
run demo_help demo --help
run graph_help diagram --help
# series images: the timing line on stderr differs from run to run; compare the CSV.
mkdir -p "$work/frames"
cp "$frame" "$work/frames/f1.png"; cp "$frame" "$work/frames/f2.png"
for exe in light full; do
  bin=$light; [ $exe = full ] && bin=$full
  "$bin" series images "$work/frames" --w2 --previews 0 --out "$work/series_$exe.csv" 2>/dev/null ||
    bad "series images through the $exe binary failed"
done
cmp -s "$work/series_light.csv" "$work/series_full.csv" || bad "series images: light and full differ"
[ "$(cat "$work/image_stdout/light/rc")" = 0 ] || bad "diagram image through the light binary failed"
[ -s "$work/image_out/light/d.csv" ] || bad "diagram image --out wrote nothing"
[ -s "$work/preprocess/light/out.png" ] || bad "preprocess wrote nothing"

# 3. Alone in a folder.
mkdir -p "$work/alone"
cp "$light" "$work/alone/forcescape"
printf 'u,v,weight\n0,1,3.5\n1,2,2\n0,2,1\n' >"$work/alone/g.csv"
"$work/alone/forcescape" diagram graph "$work/alone/g.csv" >"$work/alone/g_light.csv" ||
  bad "diagram graph fails without forcescape-cv next to the light binary"
"$full" diagram graph "$work/alone/g.csv" >"$work/alone/g_full.csv"
cmp -s "$work/alone/g_light.csv" "$work/alone/g_full.csv" || bad "diagram graph: light and full differ"
"$work/alone/forcescape" diagram image "$frame" >/dev/null 2>"$work/alone/err"
rc=$?
[ $rc -eq 127 ] || bad "image command without forcescape-cv: exit $rc, expected 127"
[ "$(wc -l <"$work/alone/err")" -eq 1 ] || bad "image command without forcescape-cv: not one line on stderr"
grep -q "forcescape-cv" "$work/alone/err" || bad "the error does not name forcescape-cv: $(cat "$work/alone/err")"
echo "alone: $(cat "$work/alone/err")"

[ $fail -eq 0 ] && echo "PASS"
exit $fail

#!/bin/bash
# The codecs plugin (imaging/src/codecs.hpp, docs/imaging.md), checked from outside:
#  1. forcescape-cv links no imgcodecs/videoio (nor GDAL, ffmpeg), in its ELF NEEDED
#     entries or in what the loader maps; the plugin is what links them;
#  2. a PNG on the fast path is read without the plugin (a bogus override changes
#     nothing); a TIFF goes through the plugin and gives the PNG's diagram;
#  3. a plugin that cannot be loaded: exit 1, one line naming the file being read and
#     every place tried with why (missing file, not a plugin);
#  4. the search order: a plugin next to the executable is taken before the build
#     tree's; one that fails to load there is passed over for the next place.
# usage: codecs_plugin_test.sh FULL_EXE PLUGIN FRAME.png
set -u
full=$(realpath "$1") plugin=$(realpath "$2") frame=$(realpath "$3")
fail=0
bad() { echo "FAIL: $*" >&2; fail=1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/forcescape_codecs_test.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
unset FORCESCAPE_CODECS_PLUGIN

# 1. Libraries.
codecs='imgcodecs|videoio|gdal|avcodec|avformat'
if command -v readelf >/dev/null; then
  if readelf -d "$full" | grep NEEDED | grep -Eiq "$codecs"; then
    bad "forcescape-cv NEEDS a codec library:"; readelf -d "$full" | grep NEEDED | grep -Ei "$codecs" >&2
  fi
  readelf -d "$plugin" | grep NEEDED | grep -q imgcodecs || bad "the plugin does not NEED imgcodecs"
  readelf -d "$plugin" | grep NEEDED | grep -q videoio || bad "the plugin does not NEED videoio"
fi
if ldd "$full" | grep -Eiq "$codecs"; then bad "forcescape-cv loads a codec library"; fi
ldd "$full" | grep -q opencv_core || bad "forcescape-cv does not link opencv_core"
echo "forcescape-cv: $(ldd "$full" | wc -l) entries in ldd; the plugin: $(ldd "$plugin" | wc -l)"

# 2. PNG without the plugin; TIFF through it.
"$full" diagram image "$frame" --out png.csv || bad "diagram image PNG failed"
FORCESCAPE_CODECS_PLUGIN=/nonexistent/libforcescape_codecs.so \
  "$full" diagram image "$frame" --out png_noplugin.csv 2>png_noplugin.err || bad "a PNG needed the plugin"
cmp -s png.csv png_noplugin.csv || bad "PNG diagram differs with a bogus plugin override"
[ -s png_noplugin.err ] && bad "stderr for a PNG with a bogus override: $(cat png_noplugin.err)"
"$full" preprocess "$frame" frame.tif --threshold none --close-radius 0 --rescale none || bad "writing a TIFF failed"
"$full" preprocess "$frame" frame.png --threshold none --close-radius 0 --rescale none || bad "writing a PNG failed"
"$full" diagram image frame.tif --out tif.csv || bad "diagram image TIFF failed"
"$full" diagram image frame.png --out tifpng.csv || bad "diagram image of the written PNG failed"
cmp -s tif.csv tifpng.csv || bad "the TIFF's diagram differs from the same pixels' PNG"

# 3. A plugin that cannot be loaded.
one_line_error() {  # NAME EXPECTED_SUBSTRINGS... ; reads $name.rc / $name.err
  local name=$1; shift
  [ "$(cat "$name.rc")" = 1 ] || bad "$name: exit $(cat "$name.rc"), expected 1"
  [ "$(wc -l <"$name.err")" = 1 ] || { bad "$name: stderr is not one line:"; cat "$name.err" >&2; }
  local s
  for s in "$@"; do grep -qF -- "$s" "$name.err" || bad "$name: stderr lacks '$s': $(cat "$name.err")"; done
  echo "$name: $(cat "$name.err")"
}
FORCESCAPE_CODECS_PLUGIN=/nonexistent/libforcescape_codecs.so "$full" diagram image frame.tif \
  >/dev/null 2>missing.err; echo $? >missing.rc
one_line_error missing "frame.tif: " "libforcescape_codecs.so" \
  "\$FORCESCAPE_CODECS_PLUGIN=/nonexistent/libforcescape_codecs.so (No such file or directory)"
FORCESCAPE_CODECS_PLUGIN=$frame "$full" series images frame.tif --out s.csv --previews 0 \
  >/dev/null 2>notelf.err; echo $? >notelf.rc
one_line_error notelf "frame.tif" "$frame ("
printf 'not a shared object\n' >fake.so
FORCESCAPE_CODECS_PLUGIN=fake.so "$full" diagram image frame.tif >/dev/null 2>relative.err
echo $? >relative.rc
one_line_error relative "frame.tif" "fake.so ("

# 4. Search order (LD_DEBUG=files shows which file the loader opened).
mkdir -p next bad
cp "$full" next/forcescape-cv && cp "$plugin" next/libforcescape_codecs.so
LD_DEBUG=files next/forcescape-cv diagram image frame.tif --out next.csv 2>next.log
grep -q "file=$work/next/libforcescape_codecs.so" next.log || bad "the plugin next to the executable was not the one loaded"
cmp -s next.csv tif.csv || bad "diagram through the plugin next to the executable differs"
cp "$full" bad/forcescape-cv && cp fake.so bad/libforcescape_codecs.so
LD_DEBUG=files bad/forcescape-cv diagram image frame.tif --out bad.csv 2>bad.log || bad "a broken plugin next to the executable was not passed over"
grep -q "file=$plugin " bad.log || grep -q "file=$plugin\b" bad.log || bad "the build tree's plugin was not loaded after a broken one"
cmp -s bad.csv tif.csv || bad "diagram through the build tree's plugin differs"

[ $fail = 0 ] && echo "codecs plugin: all checks passed"
exit $fail

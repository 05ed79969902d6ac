// The files this process has read (issue 12: no output may be an input). Every reader
// notes the file it opens (by device and inode, so through symlinks and hard links), and
// io::OutputFile refuses to replace one of them: `series images frames/ --out
// frames/frame_0001.png` or `preprocess a.png a.png` stop with one line instead of
// destroying an input. A few dozen bytes a file; 300,000 frames are a few MB.
#pragma once
#include <optional>
#include <string>

namespace forcescape::io {

// Notes `path` as read by this process (a path that cannot be stat'ed is ignored).
void note_input(const std::string& path);
// The path under which the file at `path` was noted as an input, if it was.
std::optional<std::string> noted_input(const std::string& path);

// Why `path` cannot be opened, for "<path>: <why>": "is a dangling symbolic link (to
// 'target', which does not exist)" for a link whose target is missing (issue 14.4: it
// read "cannot list the folder" or "no such file", which sends one looking for the link
// itself), otherwise `fallback` (e.g. "no such file", "cannot open file").
std::string cannot_open_reason(const std::string& path, const std::string& fallback);
// True when `path` is a symbolic link whose target does not exist.
bool is_dangling_symlink(const std::string& path);

}  // namespace forcescape::io

"""Files that cannot be opened are OSErrors naming the file, before any C++ reader runs."""
import errno
import glob
import os


def check_readable(path, what="file"):
    path = os.fspath(path)
    if os.path.isdir(path):
        if what == "file":
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), path)
        if not os.access(path, os.R_OK | os.X_OK):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), path)
        return path
    with open(path, "rb"):  # FileNotFoundError / PermissionError with .filename
        pass
    return path


def check_frames(spec):
    """A folder, a glob, a multi-page TIFF or a video."""
    spec = os.fspath(spec)
    if any(c in spec for c in "*?["):
        if not glob.glob(spec):
            raise FileNotFoundError(errno.ENOENT, "no file matches the pattern", spec)
        return spec
    return check_readable(spec, "folder" if os.path.isdir(spec) else "file")

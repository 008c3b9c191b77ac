"""Files written whole or not at all (docs/hardening.md, "Whole files"): the figures,
replay.html, the sweep report and the results index.

The content goes to an unnamed file in the target's folder (O_TMPFILE), which is given
the name NAME.tmp only once it is complete and renamed over NAME at once: a kill while it
is written (a figure takes a second) leaves nothing behind, where a named NAME.tmp was
left before. File systems without O_TMPFILE get the named NAME.tmp as before; a page's
NAME.tmp is removed by its next write, and the figures' (any left in a figures/ folder)
by `remove_stale_temps` when figures are next made into that folder.
"""

import os
import re

# NAME.tmp of the files the report writes: one component, no leading dot.
_OURS = re.compile(r"[^./][^/]*\.(png|svg)\.tmp")


def write_whole(path, write, binary=False):
    """Calls write(fh) on a file that becomes `path` only when write returned."""
    folder = os.path.dirname(path) or "."
    tmp = path + ".tmp"
    flags = getattr(os, "O_TMPFILE", 0)
    fd = None
    if flags:
        try:
            fd = os.open(folder, flags | os.O_WRONLY | os.O_CLOEXEC, 0o666)
        except OSError:  # not supported by this file system: a named one below
            fd = None
    if fd is None:
        try:
            with open(tmp, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})) as fh:
                write(fh)
            os.replace(tmp, path)
        except BaseException:
            if os.path.lexists(tmp):
                os.remove(tmp)
            raise
        return path
    with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"encoding": "utf-8"})) as fh:
        write(fh)
        fh.flush()
        # A name for the finished file (a link's target is never written: the old
        # NAME.tmp, whatever it is, is removed first), then the rename over NAME.
        if os.path.lexists(tmp):
            os.remove(tmp)
        # linkat(AT_SYMLINK_FOLLOW) of the descriptor's /proc entry: os.link calls
        # link(2), which does not follow it, unless a dir_fd is given.
        proc = os.open("/proc/self/fd", os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
        try:
            os.link(str(fh.fileno()), tmp, src_dir_fd=proc, follow_symlinks=True)
        finally:
            os.close(proc)
    try:
        os.replace(tmp, path)
    except BaseException:
        os.remove(tmp)
        raise
    return path


def remove_stale_temps(folder):
    """Removes the NAME.tmp files of figures (`*.png.tmp`, `*.svg.tmp`) that a killed
    report left in the figures folder `folder`; nothing else is touched."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        p = os.path.join(folder, name)
        if _OURS.fullmatch(name) and os.path.isfile(p) and not os.path.islink(p):
            try:
                os.remove(p)
            except OSError:
                pass

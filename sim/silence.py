"""What native code prints, silenced: :func:`silenced` sends file descriptors 1 and 2 (standard output and error)
to the null device for the length of a ``with`` block, for libraries whose C code writes there directly (PyBullet's
build banner on import, Ray's connection warnings) where Python's ``sys.stdout``/``sys.stderr`` cannot catch it."""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def silenced(fds: tuple[int, ...] = (1, 2)) -> Iterator[None]:
    """Within the block, ``fds`` write to the null device; what C stdio buffered is flushed before they are given
    back. Exceptions pass through as usual. Where a descriptor cannot be copied (none open), nothing is silenced."""
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        saved = [os.dup(fd) for fd in fds]
    except OSError:
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(null, fd)
        yield
    finally:
        try:
            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):  # no C library to ask (not on a POSIX system)
            pass
        for fd, copy in zip(fds, saved):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(null)

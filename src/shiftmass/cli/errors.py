"""User-facing error messages of the command line: one line naming the path, address or key, and what to do.

:func:`describe` turns an exception raised by a command into that line (or returns None for an exception
that is a bug, which then keeps its traceback). Operating-system errors name the path from the exception
and a remedy chosen by the error number; :class:`UserError` carries a message written at the place the
problem is known.
"""

from __future__ import annotations

import errno

EXIT_USAGE = 2


class UserError(ValueError):
    """A problem of the user's input or environment, with a complete message (exit code 2)."""


_REMEDIES = {
    errno.ENOENT: "no such file or directory; check the path",
    errno.EACCES: "permission denied; make it accessible or choose another path",
    errno.EPERM: "operation not permitted; make it accessible or choose another path",
    errno.EROFS: "read-only file system; choose a writable location",
    errno.ENOSPC: "no space left on the device; free some space or choose another location (--out)",
    errno.EDQUOT: "disk quota exceeded; free some space or choose another location (--out)",
    errno.EFBIG: "file too large for the file-size limit of this process (ulimit -f); raise the limit or "
                 "write less (fewer samples, a longer outputs.interval_s)",
    errno.EISDIR: "is a directory; give a file",
    errno.ENOTDIR: "a part of the path is not a directory; check the path",
    errno.EEXIST: "already exists; remove it or choose another path",
    errno.ENAMETOOLONG: "file name too long; choose a shorter path",
    errno.ELOOP: "too many symbolic links; check the path",
    errno.EMFILE: "too many open files; raise the limit (ulimit -n)",
    errno.ECONNREFUSED: "connection refused; check the address and that the service runs",
    errno.ETIMEDOUT: "connection timed out; check the address and the network",
    errno.EHOSTUNREACH: "host unreachable; check the address and the network",
    errno.ENETUNREACH: "network unreachable; check the address and the network",
}


def os_error_text(exc: OSError) -> str:
    """``PATH: what happened; what to do`` for an operating-system error."""
    if exc.errno is None or exc.strerror is None:
        text = str(exc) or type(exc).__name__
        code = _errno_in_text(text)
        remedy = _REMEDIES.get(code) if code is not None else None
        return f"{text}; {remedy}" if remedy else text
    remedy = _REMEDIES.get(exc.errno, exc.strerror)
    if exc.filename is None:
        return f"{exc.strerror} ({remedy})" if remedy != exc.strerror else exc.strerror
    target = str(exc.filename) if exc.filename2 is None else f"{exc.filename} → {exc.filename2}"
    return f"{target}: {remedy}"


def _errno_in_text(text: str) -> int | None:
    """An error number named in a library message (h5py: ``errno = 28``, ``No space left on device``)."""
    import os
    import re

    match = re.search(r"errno\s*=\s*(\d+)", text)
    if match:
        return int(match.group(1))
    for code in _REMEDIES:
        if os.strerror(code).lower() in text.lower():
            return code
    return None


def describe(exc: BaseException) -> str | None:
    """The one-line message of a user error, or None when ``exc`` is not one (a bug)."""
    if isinstance(exc, MemoryError):
        return ("ran out of memory; `shiftmass check` estimates the memory a scenario needs: reduce "
                "campaign.batch_size, the output points (outputs.interval_s, orbit.duration_*) or --workers")
    if isinstance(exc, UnicodeError):
        return f"not UTF-8 text ({exc})"
    if isinstance(exc, (ValueError, FileNotFoundError)) and getattr(exc, "errno", None) is None:
        return str(exc)
    if isinstance(exc, OSError):
        return os_error_text(exc)
    return None

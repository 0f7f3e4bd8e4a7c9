"""Checks of the output locations a command will write, done before any work starts.

Every error names the option and the path and says what to do (:class:`shiftmass.cli.errors.UserError`).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from shiftmass.cli.errors import UserError, os_error_text


def nearest_existing(path: Path) -> Path:
    """``path`` or its closest ancestor that exists."""
    path = Path(os.path.abspath(path))
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def check_writable_folder(path: Path, option: str) -> None:
    """Raise unless ``path`` is (or can be created as) a folder this process may write into. Writes nothing
    that stays: a probe file is created and removed in the closest existing folder."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} {path} is a file; give a folder (existing or new)")
    existing = nearest_existing(path)
    if not existing.is_dir():
        raise UserError(f"{option} {path}: {existing} is a file, so {path} cannot be created; choose another path")
    try:
        descriptor, probe = tempfile.mkstemp(prefix=".shiftmass-probe-", suffix=".tmp", dir=existing)
    except OSError as exc:
        raise UserError(f"{option} {path}: cannot write in {existing}: {os_error_text(exc).split(': ', 1)[-1]}") from None
    os.close(descriptor)
    os.unlink(probe)


def inside(root: Path, path: Path) -> bool:
    """Whether ``path`` lies inside ``root`` (after resolving ``..`` and symbolic links)."""
    root, path = Path(root).resolve(), Path(path).resolve()
    return path == root or root in path.parents


def output_under(root: Path, name: str) -> Path:
    """``root / name``, refused when ``name`` would lead outside ``root`` (scenario names are checked to be
    safe file names already; this guards every other caller)."""
    out = Path(root) / name
    if Path(name).is_absolute() or not inside(root, out) or out.resolve() == Path(root).resolve():
        raise UserError(f"scenario.name = {name!r} would write outside {root}/; use a plain name "
                        "(letters, digits, . _ -) or give --out")
    return out

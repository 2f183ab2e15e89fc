"""Output paths checked before any solving: a bad --out fails at once, not after the run.

A figure file needs a format matplotlib can write (decided by its extension) and a
place it can be created or overwritten; a study directory must take files, or be
creatable. Each check leaves nothing behind.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["OutputPathError", "figure_formats", "check_figure_path", "check_output_directory"]


class OutputPathError(ValueError):
    """An output path that cannot be written, or a format that is not supported."""


def figure_formats() -> list:
    """The file extensions matplotlib can save figures as (png, svg, pdf, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def check_figure_path(path: str | os.PathLike, option: str = "--out") -> Path:
    """Raise OutputPathError unless a figure can be saved at path (format and permissions)."""
    p = Path(path)
    fmt = p.suffix.lower().lstrip(".")
    formats = figure_formats()
    if fmt not in formats:
        what = f"'.{fmt}'" if fmt else "no extension"
        raise OutputPathError(f"{option} {p}: unsupported figure format ({what}); use one of: {', '.join(formats)}")
    _check_writable_file(p, option)
    return p


def _check_writable_file(p: Path, option: str) -> None:
    parent = p.parent
    if not parent.is_dir():
        raise OutputPathError(f"{option} {p}: directory '{parent}' does not exist")
    try:
        if p.exists():
            if not p.is_file():
                raise OutputPathError(f"{option} {p}: exists and is not a regular file")
            with open(p, "ab"):  # opened for writing without truncating what is there
                pass
        else:
            with open(p, "xb"):  # the file itself, created and removed again
                pass
            p.unlink()
    except OSError as exc:
        raise OutputPathError(f"{option} {p}: cannot write there: {exc.strerror or exc}") from None


def check_output_directory(path: str | os.PathLike, option: str = "--out") -> Path:
    """Check that the directory exists and takes files, or can be created (by checking
    its nearest existing parent); nothing is created."""
    p = Path(path)
    probe = p
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise OutputPathError(f"{option} {p}: '{probe}' exists and is not a directory")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        raise OutputPathError(f"{option} {p}: cannot write into '{probe}': {exc.strerror or exc}") from None
    return p

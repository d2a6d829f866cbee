"""Output formats by file extension: which extensions a still picture and an animation may end
in, refused up front (before any run) with one line naming the option; and the one place a
matplotlib figure is saved, atomically, in the format its extension names.

Importing this module is light (no matplotlib, no numpy): the commands check their output paths
with it before they load a map or run anything."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputFileError

#: still pictures (``--plot``, report plots): extension -> matplotlib's format name
PLOT_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf", ".jpg": "jpeg", ".jpeg": "jpeg"}
#: animations (``--gif``): extension -> format; MP4 needs imageio's ffmpeg plugin
ANIMATION_FORMATS = {".gif": "gif", ".mp4": "mp4"}
FFMPEG_PACKAGE = "imageio-ffmpeg"


@dataclass(frozen=True)
class Written:
    """A file a renderer wrote: where, in which format, and how many frames (1 for a picture)."""

    path: Path
    format: str
    frames: int = 1


def _listed(exts) -> str:
    exts = list(exts)
    return ", ".join(exts[:-1]) + " or " + exts[-1]


def plot_format(path: str | os.PathLike, option: str = "--plot") -> str:
    """The format a still picture at ``path`` is written in, from its extension (any case);
    an extension that is not one of :data:`PLOT_FORMATS`: ``InputFileError`` naming ``option``."""
    suffix = Path(path).suffix.lower()
    if suffix not in PLOT_FORMATS:
        what = f"extension {suffix!r}" if suffix else "no extension"
        raise InputFileError(f"{option} has {what}: write a picture as {_listed(PLOT_FORMATS)}", source=str(path))
    return PLOT_FORMATS[suffix]


def ffmpeg_missing() -> bool:
    """True when imageio's ffmpeg plugin (the ``imageio-ffmpeg`` package) cannot be imported."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return True
    return False


def animation_format(path: str | os.PathLike, option: str = "--gif") -> str:
    """``"gif"`` or ``"mp4"`` from the extension of ``path``; anything else, or .mp4 without
    imageio's ffmpeg plugin: ``InputFileError`` naming ``option`` (and the missing package)."""
    suffix = Path(path).suffix.lower()
    if suffix not in ANIMATION_FORMATS:
        what = f"extension {suffix!r}" if suffix else "no extension"
        raise InputFileError(f"{option} has {what}: write an animation as {_listed(ANIMATION_FORMATS)}",
                             source=str(path))
    fmt = ANIMATION_FORMATS[suffix]
    if fmt == "mp4" and ffmpeg_missing():
        raise InputFileError(f"{option}: writing MP4 needs the {FFMPEG_PACKAGE} package, which is not installed "
                             f"(pip install {FFMPEG_PACKAGE}), or write a .gif", source=str(path))
    return fmt


def save_figure(fig, path: str | os.PathLike, option: str, dpi: float, **kwargs) -> Written:
    """Save ``fig`` to ``path`` atomically in the format its extension names and return what was
    written."""
    from ..io import atomic_path

    fmt = plot_format(path, option)
    with atomic_path(path, option) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt, **kwargs)
    return Written(Path(path), fmt)

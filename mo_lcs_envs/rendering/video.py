"""Writing rendered frames to disk: animated GIFs and MP4s of rollouts and single PNG snapshots.

Pillow (the ``media`` extra) and imageio-ffmpeg (the ``video`` extra) are optional and imported only
when a file is written.
Files are written atomically: to a temporary file in the target directory, then ``os.replace``d onto
the target, so a reader (a docs build, a browser) never sees a half-written image.
"""

from __future__ import annotations

import errno
import os
import subprocess
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from mo_lcs_envs._files import atomic_path, write_atomically

__all__ = ["decodes", "mp4_available", "save_gif", "save_mp4", "save_png"]

# GIF frame delays are stored in hundredths of a second, so faster rates cannot be represented.
MAX_GIF_FPS = 100
MAX_MP4_FPS = 1000  # far above any display rate; an absurd rate makes ffmpeg fail
# An encoder that fails with less room than this left beside its file is taken to have filled the disk.
DISK_FULL_BYTES = 1 << 20
DECODE_SECONDS = 120  # ffmpeg decodes a rollout's few hundred small frames in well under a second


def save_gif(frames: Sequence[np.ndarray], path: str | os.PathLike[str], fps: int) -> Path:
    """Writes ``frames`` (``uint8`` ``HxWx3``, all the same shape) as a GIF looping forever.

    Pillow merges consecutive identical frames into one frame with the summed delay, so the file may
    hold fewer frames than given while playing for the same time. Returns the path written.
    """
    if isinstance(fps, bool) or not isinstance(fps, int) or not 0 < fps <= MAX_GIF_FPS:
        raise ValueError(f"fps must be an int in 1..{MAX_GIF_FPS} (GIF delays are in 1/100 s), got {fps!r}")
    arrays = _validate_frames(frames)
    image_module = _import_pil()
    images = [image_module.fromarray(frame) for frame in arrays]  # uint8 HxWx3: RGB (mode= is deprecated)
    duration_ms = round(1000 / fps)
    return write_atomically(
        Path(path),
        lambda fh: images[0].save(
            fh, format="GIF", save_all=True, append_images=images[1:], duration=duration_ms, loop=0
        ),
    )


def mp4_available() -> bool:
    """Whether an MP4 encoder is installed (imageio with its ffmpeg plugin: the ``video`` extra)."""
    try:
        import imageio.v2  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


def save_mp4(frames: Sequence[np.ndarray], path: str | os.PathLike[str], fps: int) -> Path:
    """Writes ``frames`` as an H.264 MP4 (imageio + imageio-ffmpeg, the ``video`` extra), atomically.

    The frames' sides must be even (yuv420p, what players expect, needs them; every frame this package
    renders has them). An encoder that fails without saying so (it wrote nothing, or a file that does
    not decode, as ffmpeg may on a full disk) is an ``OSError``, and the file that was there is kept.
    """
    if isinstance(fps, bool) or not isinstance(fps, int) or not 0 < fps <= MAX_MP4_FPS:
        raise ValueError(f"fps must be an int in 1..{MAX_MP4_FPS}, got {fps!r}")
    arrays = _validate_frames(frames)
    height, width = arrays[0].shape[:2]
    if height % 2 or width % 2:
        raise ValueError(f"MP4 frames need even sides (yuv420p), got {height}x{width}")
    if not mp4_available():
        raise ImportError('Writing MP4 files needs imageio-ffmpeg: pip install "mo-lcs-envs[video]"')
    import imageio.v2 as imageio

    # ffmpeg picks the container from the suffix, so the temporary file keeps ".mp4"
    with atomic_path(path, suffix=".tmp.mp4") as temporary:
        frames_any: list[Any] = list(arrays)  # imageio's stub wants List[ArrayLike] (list is invariant)
        try:
            imageio.mimwrite(
                temporary, frames_any, fps=fps, codec="libx264", macro_block_size=2, ffmpeg_log_level="quiet"
            )  # quiet: its failures are found and said below, in one line
        except (OSError, RuntimeError) as error:
            if isinstance(error, OSError) and error.errno is not None:
                raise  # the system's own error (a full disk says so)
            _raise_if_disk_full(temporary, path)  # ffmpeg's exit, which does not say why
            raise OSError(
                f"the MP4 encoder failed for {path} ({error}); the old file, if any, is kept"
            ) from None
        failure = "wrote nothing" if temporary.stat().st_size == 0 else None  # imageio may not raise
        if failure is None and not decodes(temporary):
            failure = "wrote a file that does not decode"
        if failure is not None:
            _raise_if_disk_full(temporary, path)
            raise OSError(f"the MP4 encoder {failure} for {path}; the old file, if any, is kept")
    return Path(path)


def _raise_if_disk_full(temporary: Path, path: str | os.PathLike[str]) -> None:
    """An encoder that failed on a disk with (almost) no room left ran out of it: say so, as a write
    that finds the disk full does (``ENOSPC``), so that a caller stops instead of trying the next file."""
    try:
        free = os.statvfs(temporary.parent)
    except (OSError, AttributeError):  # no statvfs (Windows)
        return
    if free.f_bavail * free.f_frsize < DISK_FULL_BYTES:
        raise OSError(errno.ENOSPC, f"cannot write {path}: {os.strerror(errno.ENOSPC)}")


def decodes(path: str | os.PathLike[str]) -> bool:
    """Whether the GIF or MP4 at ``path`` decodes, every frame of it (a file cut short by a full disk or
    a killed encoder does not). Needs Pillow for a GIF and imageio-ffmpeg for an MP4 (an ``ImportError``
    without them)."""
    path = Path(path)
    if path.suffix.lower() == ".mp4":
        if not mp4_available():
            raise ImportError('Checking MP4 files needs imageio-ffmpeg: pip install "mo-lcs-envs[video]"')
        import imageio_ffmpeg

        command = [
            imageio_ffmpeg.get_ffmpeg_exe(),
            "-v",
            "error",
            "-nostdin",
            "-i",
            str(path),
            "-f",
            "null",
            "-",
        ]
        try:
            decoded = subprocess.run(command, capture_output=True, text=True, timeout=DECODE_SECONDS)
        except subprocess.TimeoutExpired:
            return False
        return decoded.returncode == 0 and not decoded.stderr.strip()
    image_module = _import_pil()
    from PIL import ImageSequence

    try:
        with image_module.open(path) as image:
            for frame in ImageSequence.Iterator(image):
                frame.load()
    except (OSError, ValueError, IndexError, SyntaxError, EOFError):  # what Pillow raises for a bad file
        return False
    return True


def save_png(frame: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """Writes one ``uint8`` ``HxWx3`` frame as a PNG. Returns the path written."""
    (array,) = _validate_frames([frame])
    image = _import_pil().fromarray(array)  # uint8 HxWx3: RGB (the mode argument is deprecated)
    return write_atomically(Path(path), lambda fh: image.save(fh, format="PNG"))


def _validate_frames(frames: Sequence[np.ndarray]) -> list[np.ndarray]:
    arrays = [np.asarray(frame) for frame in frames]
    if not arrays:
        raise ValueError("frames must not be empty")
    for index, array in enumerate(arrays):
        if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] != 3 or 0 in array.shape:
            raise ValueError(
                f"frame {index} must be a uint8 array of shape (H, W, 3) with H, W > 0, "
                f"got dtype {array.dtype} and shape {array.shape}"
            )
    shapes = {array.shape for array in arrays}
    if len(shapes) != 1:
        raise ValueError(f"all frames must have the same shape, got {sorted(shapes)}")
    # Pillow reads the buffer directly and needs it C-contiguous (a sliced frame may not be).
    return [np.ascontiguousarray(array) for array in arrays]


def _import_pil() -> ModuleType:
    try:
        from PIL import Image
    except ImportError as error:
        raise ImportError('Writing GIF/PNG files needs Pillow: pip install "mo-lcs-envs[media]"') from error
    return Image

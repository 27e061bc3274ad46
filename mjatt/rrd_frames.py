"""The frame layout of an ``.rrd`` file, read from its headers alone: how much of a file is whole frames.

The writer (:mod:`mjatt.recording`, to cut a damaged file back to its last whole chunk) and the reader
(:mod:`mjatt.inspect`, to read a damaged file as far as it is intact) both need it; neither imports the
other for it.  Layout: a 12-byte file header ``RRF2…``, then frames of a 16-byte header (kind, length:
two little-endian u64) and ``length`` bytes; kind 0 is the end-of-stream frame, after which the footer
follows.
"""

from __future__ import annotations

import os
import struct
from pathlib import Path

__all__ = ["whole_frames"]

_FILE_HEADER, _FRAME_HEADER, _END = 12, 16, 0


def whole_frames(path: str | Path) -> tuple[int, list[int], int, bool]:
    """(length of the prefix made of whole frames, the end offset of each whole frame, the file size,
    whether the stream's end frame is among them).  Reads only the frame headers."""
    size = os.path.getsize(path)
    ends: list[int] = []
    with open(path, "rb") as fh:
        if fh.read(4) != b"RRF2":
            return 0, ends, size, False
        pos = _FILE_HEADER
        while pos + _FRAME_HEADER <= size:
            fh.seek(pos)
            kind, length = struct.unpack("<QQ", fh.read(_FRAME_HEADER))
            if pos + _FRAME_HEADER + length > size:
                break
            pos += _FRAME_HEADER + length
            ends.append(pos)
            if kind == _END:
                return size, ends, size, True  # what follows the end frame is the footer
    return (ends[-1] if ends else _FILE_HEADER), ends, size, False

"""MCAP attachments of a capture: the cell model a capture was recorded with (format version 2).

The writer stores them (`CaptureWriter.add_attachment`, in every file of a rotated set); this module reads them
back and unpacks the cell model to a directory. Names are `cell/<path relative to the cell's directory>`; the
cell.yaml itself has media type `MEDIA_CELL`. A capture without attachments (format version 1) has none, and a
damaged file gives what could be read before the damage.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from analyzer.capture.format import CELL_PREFIX, MEDIA_CELL


@dataclass(frozen=True)
class Attachment:
    name: str
    media_type: str
    data: bytes
    log_time: int = 0


_MEDIA = {".yaml": "application/yaml", ".yml": "application/yaml", ".urdf": "application/xml",
          ".xml": "application/xml", ".stl": "model/stl", ".obj": "model/obj", ".dae": "model/vnd.collada+xml"}


def media_type(name: str) -> str:
    return _MEDIA.get(PurePosixPath(name).suffix.lower(), "application/octet-stream")


def cell_attachments(files: Iterable[tuple[str, bytes]], cell: str) -> list[Attachment]:
    """A cell bundle's files as attachments; `cell` is the cell.yaml's relative name."""
    return [Attachment(CELL_PREFIX + name, MEDIA_CELL if name == cell else media_type(name), data)
            for name, data in files]


def read_attachments(path: Path | str) -> list[Attachment]:
    """The attachments of one capture file, in file order (none for a file that is not readable MCAP)."""
    from mcap.reader import make_reader

    out: list[Attachment] = []
    try:
        with open(path, "rb") as f:
            for a in make_reader(f).iter_attachments():
                out.append(Attachment(a.name, a.media_type, bytes(a.data), a.log_time))
    except Exception:  # damage after the attachments (they are written first) or not MCAP: keep what was read
        pass
    return out


def extract_cell(paths: Iterable[Path | str], dest: Path) -> Path | None:
    """Unpack the cell model stored in the capture's first file that has one into `dest`; return the path of
    its cell.yaml, or None when the capture carries no cell."""
    for path in paths:
        atts = [a for a in read_attachments(path) if a.name.startswith(CELL_PREFIX)]
        cell = next((a for a in atts if a.media_type == MEDIA_CELL), None)
        if cell is None:
            continue
        root = dest.resolve()
        for a in atts:
            target = (root / a.name[len(CELL_PREFIX):]).resolve()
            if root not in target.parents:  # a name like cell/../../x must not write outside dest
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(a.data)
        return root / cell.name[len(CELL_PREFIX):]
    return None

"""A cell model as the set of files it was read from: what `record --cell` stores in a capture, and what names
the model in a report (file name and a hash over every file, so "cell.yaml" on two laptops can be told apart)."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # a bundle is read and unpacked without pinocchio: `check` of a capture without a cell
    from analyzer.cell.cell import Cell


@dataclass(frozen=True)
class CellBundle:
    cell: str  # the cell.yaml's name within the bundle ("cell.yaml", or "cells/a/cell.yaml")
    files: tuple[tuple[str, bytes], ...]  # (relative POSIX name, content), cell.yaml first

    @property
    def digest(self) -> str:
        return bundle_digest(self.files)

    @property
    def name(self) -> str:
        return PurePosixPath(self.cell).name


def bundle_digest(files: tuple[tuple[str, bytes], ...] | list[tuple[str, bytes]]) -> str:
    """`sha256:` and 12 hex digits over every (name, content), in name order: one model, one name."""
    h = hashlib.sha256()
    for name, data in sorted(files):
        h.update(name.encode("utf-8") + b"\0" + len(data).to_bytes(8, "little") + data)
    return "sha256:" + h.hexdigest()[:12]


def bundle_of(cell: Cell) -> CellBundle:
    """The cell's files relative to the directory that holds them all, so the layout (URDF beside cell.yaml,
    meshes under the URDF's package) survives being unpacked elsewhere."""
    files = list(dict.fromkeys(Path(f).resolve() for f in (cell.path, *cell.files)))
    root = Path(os.path.commonpath([str(f.parent) for f in files]))
    out = tuple((f.relative_to(root).as_posix(), f.read_bytes()) for f in files)
    return CellBundle(out[0][0], out)

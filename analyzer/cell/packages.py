"""The one resolver of mesh file names in a URDF (`package://`, `file://`, relative), for our checks and pinocchio.

How this works: `MeshResolver.resolve` finds a mesh as ROS tools do, in this order: the cell's `package_dirs`
(relative to cell.yaml), the URDF's directory and its parent, every `ROS_PACKAGE_PATH` entry, and
`share/` of every `AMENT_PREFIX_PATH` prefix. For `package://PKG/REST` a directory D matches as `D/PKG/REST`
(D holds packages) or, when D is the package itself, `D/REST`. `urdf_with_resolved_meshes` rewrites every mesh
of a URDF to the absolute path found here before pinocchio reads it, so pinocchio's own search (which differs)
never decides. When a mesh is missing, the error lists each directory tried.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path


class MeshNotFound(Exception):
    """A mesh the URDF names cannot be found; the message lists where it was looked for."""


class MeshResolver:
    def __init__(self, urdf: Path, package_dirs: Sequence[str | Path] = (),
                 environ: Mapping[str, str] | None = None) -> None:
        env = os.environ if environ is None else environ
        self.urdf_dir = urdf.parent
        self.own = list(dict.fromkeys([*(Path(d) for d in package_dirs), urdf.parent, urdf.parent.parent]))
        ros = [Path(p) for p in env.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
        ament = [Path(p) / "share" for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
        self.dirs = list(dict.fromkeys(self.own + ros + ament))  # in order, without repeats

    def candidates(self, filename: str) -> list[Path]:
        if filename.startswith("file://"):
            return [Path(filename[len("file://"):])]
        if filename.startswith("package://"):
            rest = filename[len("package://"):]
            pkg, _, tail = rest.partition("/")
            out = []
            for d in self.dirs:
                out.append(d / rest)
                if tail and (d.name == pkg or d in self.own):
                    out.append(d / tail)  # D is the package itself (always tried for the cell's own dirs)
            return out
        p = Path(filename)
        return [p if p.is_absolute() else self.urdf_dir / p]

    def resolve(self, filename: str) -> Path:
        cands = self.candidates(filename)
        for c in cands:
            if c.is_file():
                return c.resolve()
        if filename.startswith("package://"):
            tried = ", ".join(str(d) for d in self.dirs)
            raise MeshNotFound(f"mesh {filename!r} not found; looked in {tried} (cell package_dirs, the URDF's "
                               "directory and its parent, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH/share)")
        raise MeshNotFound(f"mesh {filename!r} not found; looked for {', '.join(str(c) for c in cands)}")


def urdf_with_resolved_meshes(urdf: Path, resolver: MeshResolver, collision_only: bool = True) -> str:
    """The URDF's text with every (collision) mesh filename replaced by the absolute path `resolver` finds.
    Raises MeshNotFound for the first one that is missing, ET.ParseError for XML that does not parse."""
    tree = ET.parse(urdf)
    path = "./link/collision/geometry/mesh" if collision_only else ".//mesh"
    for mesh in tree.getroot().iterfind(path):
        mesh.set("filename", str(resolver.resolve(mesh.get("filename", ""))))
    return ET.tostring(tree.getroot(), encoding="unicode")

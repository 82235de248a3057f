"""What a batch is given: capture files, rotated sets and directories -> one `CaptureInput` per capture.

A rotated set (`<stem>-001.mcap`, `<stem>-002.mcap`, ... written by `record --rotate-*`) is one capture: files of
one directory group when their names say so *and* their metadata agrees (same `session_start`, `part` equal to
the number in the name), so two sessions that happen to share a stem stay apart. Directories are searched
recursively for `*.mcap` and pcap files (`*.pcap`, `*.pcapng`, ...: imported by the task); a file named on the command line is taken whatever its suffix.

Also here: the facts a cached result is keyed by (content hash, rules version, cell fingerprint) and the cell
map (`--cell-map`: cell id -> cell.yaml).
"""

from __future__ import annotations

import glob
import hashlib
import json
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from analyzer.capture.format import CaptureError, is_pcap_path
from analyzer.capture.reader import read_metadata

_PART = re.compile(r"^(?P<stem>.+)-(?P<part>\d{3,})$")
_CELL_FILES = (".urdf", ".xacro", ".stl", ".dae", ".obj", ".ply", ".yaml", ".yml")


class FleetInputError(Exception):
    """A batch argument or the cell map is wrong; the message is one line naming the file or key."""


@dataclass(frozen=True, slots=True)
class CaptureInput:
    """One capture of the batch: how commands name it, its files in order, and its metadata (first file)."""

    name: str  # a file path, or for a rotated set the glob that `check`/`report` take (absolute)
    paths: tuple[str, ...]
    meta: Mapping[str, str] = field(default_factory=dict)
    stat: str = ""  # sizes and mtimes of the files: an unchanged capture is not hashed again

    @property
    def site(self) -> str | None:
        return self.meta.get("site") or None

    @property
    def cell_id(self) -> str | None:
        return self.meta.get("cell_id") or None

    @property
    def controller(self) -> str | None:
        return self.meta.get("upstream") or self.meta.get("controller") or None


def _files(args: Sequence[str]) -> list[Path]:
    out: list[Path] = []
    for arg in args:
        p = Path(arg)
        if p.is_file():
            out.append(p)
        elif p.is_dir():  # MCAP captures, and passive ones (pcap, pcapng: imported by the task)
            found = sorted(x for x in p.rglob("*") if x.is_file() and (x.suffix == ".mcap" or is_pcap_path(x)))
            if not found:
                raise FleetInputError(f"{arg}: directory holds no .mcap or .pcap file")
            out.extend(found)
        elif glob.has_magic(arg):
            found = sorted(Path(x) for x in glob.glob(arg, recursive=True) if Path(x).is_file())
            if not found:
                raise FleetInputError(f"{arg}: no capture file matches")
            out.extend(found)
        else:
            raise FleetInputError(f"{arg}: no such capture file, directory or glob")
    seen: set[Path] = set()
    unique = []
    for f in out:
        r = f.resolve()
        if r not in seen:
            seen.add(r)
            unique.append(r)
    return unique


def _meta(path: Path) -> dict[str, str]:
    if is_pcap_path(path):  # a passive capture has no metadata of ours: no site, no cell id
        return {}
    try:
        return read_metadata([path])[0]
    except CaptureError:  # not an MCAP file at all: a capture of its own, whose check says why
        return {}


def _stat(paths: Iterable[str]) -> str:
    out = []
    for p in paths:
        try:
            st = Path(p).stat()
            out.append([p, st.st_size, st.st_mtime_ns])
        except OSError:
            out.append([p, -1, -1])
    return json.dumps(out, separators=(",", ":"))


def discover(args: Sequence[str]) -> list[CaptureInput]:
    """The captures named by files, directories and globs, each once, sets grouped, in name order."""
    sets: dict[tuple[Path, str, str], list[tuple[int, Path, dict[str, str]]]] = {}
    singles: list[CaptureInput] = []
    for f in _files(args):
        meta = _meta(f)
        m = _PART.match(f.stem) if f.suffix == ".mcap" else None
        start = meta.get("session_start")
        if m is not None and start and meta.get("part") == str(int(m["part"])):
            sets.setdefault((f.parent, m["stem"], start), []).append((int(m["part"]), f, meta))
        else:
            singles.append(CaptureInput(str(f), (str(f),), meta, _stat([str(f)])))
    for (parent, stem, _start), parts in sets.items():
        parts.sort()
        paths = tuple(str(p) for _, p, _ in parts)
        if len(parts) == 1:
            singles.append(CaptureInput(paths[0], paths, parts[0][2], _stat(paths)))
        else:
            name = str(parent / f"{glob.escape(stem)}-*.mcap")
            singles.append(CaptureInput(name, paths, parts[0][2], _stat(paths)))
    return sorted(singles, key=lambda c: c.name)


def content_hash(paths: Sequence[str]) -> str:
    """sha256 of the files' bytes, file by file in order (a set's hash changes when a part is added)."""
    h = hashlib.sha256()
    for p in paths:
        try:
            with open(p, "rb") as fh:
                h.update(hashlib.file_digest(fh, "sha256").digest())
        except OSError as e:
            h.update(f"unreadable:{p}:{e.strerror}".encode())
    return h.hexdigest()


def rules_version(rules_dir: Path, api_version: str) -> str:
    """The API version and a hash of every rules file: a changed fact or catalog entry is a new version."""
    h = hashlib.sha256()
    for f in sorted(rules_dir.glob("*.yaml")):
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return f"{api_version}+{h.hexdigest()[:12]}"


def cell_fingerprint(cell: Path) -> str:
    """A hash of the cell file and the model files beside it (URDF, meshes): a changed cell is checked again."""
    h = hashlib.sha256(cell.read_bytes())
    for f in sorted(cell.parent.rglob("*")):
        if f.is_file() and f.suffix.lower() in _CELL_FILES and f != cell and f.stat().st_size < 64 * 1024 * 1024:
            h.update(str(f.relative_to(cell.parent)).encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]


def overlay_version(path: Path) -> str:
    """The overlay column and its part of the key: the file's name and a hash of its bytes, so an edited overlay
    re-checks every capture and the rows say which one judged them."""
    return f"{path.name}@{hashlib.sha256(path.read_bytes()).hexdigest()[:12]}"


def result_key(content: str, tool: str, rules: str, overlay: str, cell: str) -> str:
    """What a cached result is valid for: the same bytes checked by the same tool, rules, overlay and cell."""
    return hashlib.sha256("\0".join((content, tool, rules, overlay, cell)).encode()).hexdigest()[:32]


def load_cell_map(path: Path) -> dict[str, Path]:
    """`cells.yaml`: a mapping of cell id -> cell file (relative to the map's directory), or `cells:` holding it."""
    try:
        raw = yaml.safe_load(path.read_text("utf-8"))
    except OSError as e:
        raise FleetInputError(f"--cell-map {path}: cannot read ({e.strerror or e})") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise FleetInputError(f"--cell-map {path}:{where} not valid YAML") from None
    if isinstance(raw, dict) and set(raw) == {"cells"}:
        raw = raw["cells"]
    if not isinstance(raw, dict):
        raise FleetInputError(f"--cell-map {path}: expected a mapping of cell id -> cell file")
    out: dict[str, Path] = {}
    for k, v in raw.items():
        if not isinstance(v, str):
            raise FleetInputError(f"--cell-map {path}: {k}: expected the path of a cell file")
        cell = (path.parent / v).resolve()
        if not cell.is_file():
            raise FleetInputError(f"--cell-map {path}: {k}: no such cell file {v}")
        out[str(k)] = cell
    return out

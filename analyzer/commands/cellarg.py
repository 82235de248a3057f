"""The cell model of `check`, `report` and `record`: a `--cell` file, or the one the capture carries."""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from analyzer.commands import fail

if TYPE_CHECKING:
    from analyzer.capture.writer import Recording
    from analyzer.cell.bundle import CellBundle


@dataclass(frozen=True)
class CellChoice:
    cell: Any  # analyzer.cell.Cell, or None: no cell model
    name: str = ""  # cell.yaml's file name
    digest: str = ""  # bundle_digest over its files
    attached: bool = False  # read from the capture's attachments
    path: Path | None = None  # the --cell file as given (None when attached)

    @property
    def note(self) -> str:
        if self.cell is None:
            return ""
        where = "stored in the capture" if self.attached else "given with --cell"
        return f"cell model {self.name} ({self.digest}, {where})"


def _load(path: Path, what: str) -> Any:
    import typer

    from analyzer.cell import CellError, load_cell

    try:
        model = load_cell(path)
    except CellError as e:
        fail(f"{what}{e}")
    for w in model.warnings:  # loads, but looks like a unit mistake: one line each, before any finding
        typer.echo(f"rapidplan-analyzer: WARNING: {w}", err=True)
    return model


@contextlib.contextmanager
def choose_cell(cell: Path | str | None, paths: Sequence[Path], announce: bool = True) -> Iterator[CellChoice]:
    """`--cell` when given, else the capture's attached cell (unpacked to a temporary directory for the
    duration of the command), else none. Says on stderr when it uses the attached one."""
    import typer

    from analyzer.cell.bundle import bundle_of

    if cell is not None:
        p = Path(cell)
        if not p.is_file():
            fail(f"--cell {cell}: no such file")
        model = _load(p, "")
        b = bundle_of(model)
        yield CellChoice(model, b.name, b.digest, False, p)
        return
    from analyzer.capture.attachments import extract_cell

    with tempfile.TemporaryDirectory(prefix="rapidplan-cell-") as tmp:
        found = extract_cell(paths, Path(tmp))
        if found is None:
            yield CellChoice(None)
            return
        model = _load(found, "the cell model stored in the capture: ")
        b = bundle_of(model)
        if announce:
            typer.echo(f"rapidplan-analyzer: using the cell model stored in the capture: {b.name} ({b.digest});"
                       " --cell FILE uses another", err=True)
        yield CellChoice(model, b.name, b.digest, True, None)


def read_bundle(cell: Path) -> CellBundle:
    """record --cell: the cell model, validated, as the files to store."""
    from analyzer.cell import CellError, load_cell
    from analyzer.cell.bundle import bundle_of

    if not cell.is_file():
        fail(f"--cell {cell}: no such file")
    try:
        return bundle_of(load_cell(cell))
    except (CellError, OSError) as e:
        fail(str(e))
        raise


def attach_cell(writer: Recording, b: CellBundle) -> None:
    """Store the cell model's files in the capture (MCAP attachments)."""
    import typer

    from analyzer.capture.attachments import cell_attachments

    for a in cell_attachments(b.files, b.cell):
        writer.add_attachment(a.name, a.media_type, a.data)
    typer.echo(f"cell model {b.name} ({b.digest}, {len(b.files)} files) stored in the capture", err=True)

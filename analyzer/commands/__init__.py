"""One module per CLI command; each owns its typer signature and imports heavy modules lazily."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    from analyzer.capture.summary import Progress
    from analyzer.protocol.spec import ApiSpec


def version_line() -> str:
    """`rapidplan-analyzer 0.1.0 (RapidPlan API 2.4; compiled core ...; Python 3.11.7)`: which core runs."""
    import platform

    from analyzer import API_VERSION, __version__, native

    return (f"rapidplan-analyzer {__version__} (RapidPlan API {API_VERSION}; {native.describe()}; "
            f"Python {platform.python_version()})")


def fail(message: str, code: int = 2) -> None:
    """One clear line on stderr and the exit code; never a traceback (nor a control character from the input)."""
    from analyzer.term import printable

    typer.echo(f"rapidplan-analyzer: {printable(message, newlines=False)}", err=True)
    raise typer.Exit(code)


RULES_OVERLAY_HELP = ("a site's rules overlay (written by `spec-diff --write-overlay`), applied over rules/: what "
                      "this controller was seen to accept")


def load_rules(overlay: Path | None = None) -> ApiSpec:
    """rules/ with a site's overlay applied; a missing or malformed file is one line and exit 2."""
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.spec import SpecError

    if overlay is not None and not overlay.is_file():
        fail(f"--rules-overlay {overlay}: no such file")
    try:
        return load_spec(None, overlay)
    except SpecError as e:
        fail(str(e))
        raise  # unreachable: fail() exits


def progress(description: str) -> Progress | None:
    """A progress bar on stderr (records, records/s, ETA) for reading a capture, or None where none is drawn
    (stderr is not an interactive terminal). It appears only once the reading has taken over a second."""
    import sys

    from analyzer.term import Progress as Bar
    from analyzer.term import is_interactive

    if not is_interactive(sys.stderr):
        return None

    def track(paths, records):  # type: ignore[no-untyped-def]
        from analyzer.capture.summary import record_count

        return Bar(description, lambda: record_count(paths), unit="records").track(records)

    return track

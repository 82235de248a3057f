"""One module per CLI command; each owns its typer signature and imports heavy modules lazily."""

from __future__ import annotations

import typer


def not_built(command: str, issue: int) -> None:
    """Say plainly that a planned command does not exist yet (exit 2: nothing was done)."""
    typer.echo(f"rapidplan-analyzer {command}: not built yet (issue #{issue})", err=True)
    raise typer.Exit(2)


def fail(message: str, code: int = 2) -> None:
    """One clear line on stderr and the exit code; never a traceback."""
    typer.echo(f"rapidplan-analyzer: {message}", err=True)
    raise typer.Exit(code)

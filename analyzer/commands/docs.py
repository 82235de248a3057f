from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import fail


def docs_dir() -> Path:
    """docs/ of the checkout when running from one, else the copy packaged in the wheel (analyzer/_docs)."""
    import analyzer

    package = Path(analyzer.__file__).resolve().parent
    checkout = package.parent / "docs"
    return checkout if (checkout / "architecture.md").is_file() else package / "_docs"


def topics() -> dict[str, Path]:
    return {p.stem: p for p in sorted(docs_dir().glob("*.md"))}


def _summary(path: Path) -> str:
    """The document's title: its first heading."""
    try:
        with path.open(encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("#"):
                    return line.lstrip("#").strip()
    except OSError:
        pass
    return ""


def docs(topic: Annotated[str | None, typer.Argument(help="a topic (e.g. rules, capture-format); none: list them")]
         = None) -> None:
    """Print the documentation shipped with the tool (the same text as docs/*.md of the source)."""
    found = topics()
    if topic is None:
        if not found:
            fail(f"no documentation found in {docs_dir()}")
        width = max(len(name) for name in found)
        for name, path in found.items():
            typer.echo(f"{name:{width}}  {_summary(path)}")
        typer.echo("\nrapidplan-analyzer docs TOPIC prints one.")
        return
    key = topic.removesuffix(".md").removeprefix("docs/")
    chosen = found.get(key)
    if chosen is None:
        near = [name for name in found if key.lower() in name or name in key.lower()]
        fail(f"no documentation topic {topic!r}; topics: {', '.join(near or found)}")
        return
    with contextlib.suppress(BrokenPipeError):  # `docs rules | head`
        typer.echo(chosen.read_text(encoding="utf-8"), nl=False)

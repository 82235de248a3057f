from __future__ import annotations

from typing import Annotated, Any

import typer

from analyzer.commands import fail


def rules(
    select: Annotated[list[str] | None, typer.Option("--select", help="only these codes, symbols or prefixes")] = None,
) -> None:
    """List the rule catalog: code, symbol, severity, whether it is implemented, and its intent."""
    from analyzer.checks.config import matches
    from analyzer.checks.registry import registry
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.spec import SpecError

    try:
        spec = load_spec()
    except SpecError as e:
        fail(str(e))
    impls = registry()
    for m in spec.catalog.rules:
        if select and not any(matches(s, m) for s in select):
            continue
        state = "" if m.symbol in impls else "  (not built yet)"
        live = "live" if m.live else "    "
        typer.echo(f"{m.code}  {m.symbol:38} {m.severity.label:8} {live}  {m.rationale}{state}")


def _show_example(ex: Any) -> list[str]:
    if isinstance(ex, list):
        from analyzer.checks.script import describe_step

        return [f"  {describe_step(st)}" for st in ex if isinstance(st, dict)]
    text = str(ex)
    if len(text) > 200:
        text = text[:120] + f"... ({len(text)} characters)"
    return [f"  {text!r}" if "\n" in text or "\r" in text else f"  {text}"]


def explain(code: Annotated[str, typer.Argument(help="a rule code (RP113) or symbol (invalid-boolean)")]) -> None:
    """Print one rule with its rationale and its bad and good example."""
    from analyzer.checks.registry import registry
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.spec import SpecError

    try:
        spec = load_spec()
    except SpecError as e:
        fail(str(e))
    m = spec.catalog.get(code)
    if m is None:
        near = [r.code for r in spec.catalog.rules if r.code.startswith(code.upper()[:4])][:5]
        fail(f"no rule {code!r}" + (f"; codes nearby: {', '.join(near)}" if near else ""))
        return
    built = "implemented" if m.symbol in registry() else "not built yet"
    typer.echo(f"{m.code} {m.symbol} ({m.severity.label}; section {m.section}; {'live' if m.live else 'offline'}; "
               f"{built})")
    typer.echo(m.rationale)
    if isinstance(m.bad, list):
        typer.echo("(> client line, < controller line, * connection or recorder event"
                   + (f"; run with the {m.cell} cell model" if m.cell else "") + ")")
    typer.echo("\nbad:")
    for ln in _show_example(m.bad):
        typer.echo(ln)
    typer.echo("\ngood:")
    for ln in _show_example(m.good):
        typer.echo(ln)

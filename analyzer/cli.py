"""The `rapidplan-analyzer` command line: one typer app, one module per command under analyzer/commands/.

Command modules import their heavy dependencies (pinocchio, pandas, asyncio servers) inside the command
function, so `--help` and light commands start fast.
"""

from __future__ import annotations

from typing import Annotated

import typer

from analyzer.commands import (
    batch,
    check,
    demo,
    diff,
    docs,
    export,
    importpcap,
    info,
    record,
    replay,
    report,
    rules,
    sim,
)

app = typer.Typer(
    name="rapidplan-analyzer",
    help="Record, validate, replay and report RapidPlan 2.4 ASCII API traffic.",
    no_args_is_help=True,
    add_completion=True,  # --install-completion / --show-completion for bash, zsh, fish, PowerShell
    pretty_exceptions_enable=False,
)

app.command("record")(record.record)
app.command("check")(check.check)
app.command("report")(report.report)
app.command("sim")(sim.sim)
app.command("demo")(demo.demo)
app.command("info")(info.info)
app.command("export")(export.export)
app.command("rules")(rules.rules)
app.command("explain")(rules.explain)
app.command("spec-diff")(check.spec_diff)
app.command("replay")(replay.replay)
app.command("diff")(diff.diff)
app.command("batch")(batch.batch)
app.command("import-pcap")(importpcap.import_pcap)
app.command("docs")(docs.docs)


def _version(value: bool) -> None:
    if value:
        from analyzer.commands import version_line

        typer.echo(version_line())
        raise typer.Exit()


@app.callback()
def _options(version: Annotated[bool, typer.Option(
        "--version", callback=_version, is_eager=True, help="print the version and which core runs, and exit")
        ] = False) -> None:
    """Record, validate, replay and report RapidPlan 2.4 ASCII API traffic."""


def main() -> None:
    app()

"""``pelton cases``: the shipped case files, to run or to start a new one from.

``pelton cases`` lists them with their descriptions; ``pelton cases show NAME`` prints one;
``pelton cases keys`` lists every key a case file may set, with its unit.
"""

from typing import Annotated

import typer

app = typer.Typer(help="Shipped case files: list them, print one to start from, list the keys.", invoke_without_command=True, no_args_is_help=False)


@app.callback()
def cases(ctx: typer.Context):
    """List the shipped cases (pelton cases show NAME prints one)."""
    if ctx.invoked_subcommand is not None:
        return
    from pelton_app import casefile as case_files

    entries = []
    for name, path in case_files.shipped().items():
        try:
            case = case_files.load(str(path))
            entries.append((name, case.kind, case.case.description))
        except case_files.CaseError as exc:
            entries.append((name, "?", f"(invalid: {exc})"))
    width = max(len(n) for n, _, _ in entries)
    kind_width = max(len(k) for _, k, _ in entries)
    for name, kind, description in entries:
        marker = " (default)" if name == case_files.DEFAULT_CASE else ""
        typer.echo(f"{name:<{width}}  {kind:<{kind_width}}  {description}{marker}")


@app.command("show")
def show(name: Annotated[str, typer.Argument(help="Shipped case name (pelton cases lists them).")]):
    """Print a shipped case file: pelton cases show jet-plate > my-case.toml."""
    from pelton_app import casefile as case_files

    found = case_files.shipped()
    if name not in found:
        typer.echo(f"error: no shipped case {name!r}{case_files.suggest(name, found)} (known: {', '.join(found)})", err=True)
        raise typer.Exit(2)
    typer.echo(found[name].read_text(), nl=False)


@app.command("keys")
def keys():
    """List every key a case file may set, with its meaning and unit."""
    from pelton_app import casefile as case_files

    rows = case_files.describe_keys()
    width = max(len(k) for k, _ in rows)
    for key, description in rows:
        typer.echo(f"{key:<{width}}  {description}")

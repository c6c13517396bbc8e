"""Regenerate the parts of the documentation that the code can write, or check them.

    python docs/generate.py           # rewrite the generated blocks and the examples' output
    python docs/generate.py --check   # exit 1 and name the stale blocks (what the tests run)

Two kinds of generated text:

* blocks of ``docs/contract.md`` between ``<!-- BEGIN GENERATED: NAME -->`` and
  ``<!-- END GENERATED: NAME -->``: the problems with their methods (``problems``), every method's
  options (``method-options``) and every generator's options (``generator-options``), written
  from the problem declarations (:data:`mobopt.problems.REGISTRY`);
* the output of the worked examples: a fenced ``console`` block whose first line is
  ``$ mobopt ...`` (optionally after ``cd "$(mktemp -d)" &&`` and ``mkdir DIR &&``) holds what
  that command prints. The command is run in a scratch folder; the ``time (s)`` column of a
  table is the one part allowed to differ when checking.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import shlex
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
CONTRACT = DOCS / "contract.md"
EXAMPLE_PAGES = sorted((DOCS / "problems").glob("*.md"))

_BLOCK = re.compile(
    r"(<!-- BEGIN GENERATED: (?P<name>[\w-]+)[^>]*-->\n)(?P<body>.*?)(<!-- END GENERATED: (?P=name) -->)",
    re.S,
)
_CONSOLE = re.compile(r"(```console\n\$ (?P<cmd>[^\n]*)\n)(?P<out>.*?)(```)", re.S)


def _cell(text: object) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def problems_table() -> str:
    from mobopt.problems import REGISTRY

    lines = [
        "| problem | sense | what | methods (default first; `*` not run by a plain `compare`) |",
        "|---|---|---|---|",
    ]
    for p in REGISTRY:
        ids = f"`{p.id}`" + (
            f" (alias {', '.join(f'`{a}`' for a in p.aliases)})" if p.aliases else ""
        )
        ordered = sorted(p.methods, key=lambda m: not m.default)
        ms = ", ".join(f"`{m.name}`{'' if m.in_compare else '*'}" for m in ordered)
        sense = "max" if p.sense == "max" else "min"
        lines.append(f"| {ids} | {sense} | {_cell(p.description)} | {ms} |")
    return "\n".join(lines) + "\n"


def _option_rows(opts) -> list[tuple[str, str, str, str]]:
    rows = []
    for o in opts.items:
        rng = o.range_text()
        kind = o.type_name() + (f" {rng}" if rng else "")
        default = "" if o.default is None else f"`{o.default!r}`"
        rows.append((f"`{o.name}`", _cell(kind), default, _cell(o.doc or "")))
    return rows


def method_options_table() -> str:
    from mobopt.problems import REGISTRY

    lines = [
        "| problem | method | kind | option | type and range | default | meaning |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in REGISTRY:
        for m in p.methods:
            kind = m.kind + (" (restricted)" if m.restricted else "")
            rows = _option_rows(m.options) or [("(none)", "", "", "")]
            for name, kind_range, default, doc in rows:
                lines.append(
                    f"| `{p.id}` | `{m.name}` | {kind} | {name} | {kind_range} | {default} | {doc} |"
                )
    return "\n".join(lines) + "\n"


def generator_options_table() -> str:
    from mobopt.problems import REGISTRY

    lines = [
        "| problem | option | type and range | default | meaning |",
        "|---|---|---|---|---|",
    ]
    for p in REGISTRY:
        if p.generator is None:
            lines.append(f"| `{p.id}` | (no generator) | | | |")
            continue
        for name, kind_range, default, doc in _option_rows(p.generator.options):
            lines.append(f"| `{p.id}` | {name} | {kind_range} | {default} | {doc} |")
    return "\n".join(lines) + "\n"


GENERATORS = {
    "problems": problems_table,
    "method-options": method_options_table,
    "generator-options": generator_options_table,
}


def render_blocks(text: str) -> str:
    def sub(m: re.Match) -> str:
        name = m.group("name")
        if name not in GENERATORS:
            raise SystemExit(f"docs/generate.py: unknown generated block {name!r}")
        return m.group(1) + GENERATORS[name]() + m.group(4)

    return _BLOCK.sub(sub, text)


def run_example(cmd: str) -> str:
    """What ``cmd`` (``mobopt ...``, possibly after ``cd "$(mktemp -d)" &&`` / ``mkdir D &&``)
    prints on standard output, run in a scratch folder."""
    from mobopt.cli import main

    parts = [p.strip() for p in cmd.split("&&")]
    cwd = os.getcwd()
    out = io.StringIO()
    with tempfile.TemporaryDirectory(prefix="mobopt-doc-") as scratch:
        os.chdir(scratch)
        try:
            for part in parts:
                words = shlex.split(part.replace('"$(mktemp -d)"', scratch))
                if words[0] == "cd":
                    os.chdir(words[1])
                elif words[0] == "mkdir":
                    os.makedirs(words[1], exist_ok=True)
                elif words[0] == "mobopt":
                    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
                        main(words[1:])
                else:
                    raise SystemExit(f"docs/generate.py: cannot run {part!r} of {cmd!r}")
        finally:
            os.chdir(cwd)
    return out.getvalue()


def examples(path: Path) -> list[tuple[str, str]]:
    """The ``(command, documented output)`` pairs of the console blocks of ``path``."""
    return [(m.group("cmd"), m.group("out")) for m in _CONSOLE.finditer(path.read_text())]


def normalise(output: str) -> str:
    """``output`` with the ``time (s)`` column of every table masked (timings vary)."""
    lines, in_table = [], False
    for line in output.splitlines():
        if line.rstrip().endswith("time (s)"):
            in_table = True
        elif not line.strip():
            in_table = False
        elif in_table and not set(line.strip()) <= {"-", " "}:
            line = re.sub(r"\s+\S+\s*$", "  ·", line)
        lines.append(line.rstrip())
    return "\n".join(lines).strip() + "\n"


def render_examples(text: str) -> str:
    return _CONSOLE.sub(lambda m: m.group(1) + run_example(m.group("cmd")) + m.group(4), text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="report stale blocks, write nothing")
    ap.add_argument("--no-examples", action="store_true", help="leave the examples' output")
    args = ap.parse_args(argv)
    stale = []
    pages = [(CONTRACT, render_blocks)]
    if not args.no_examples:
        pages += [(p, render_examples) for p in EXAMPLE_PAGES]
    for path, render in pages:
        old = path.read_text()
        new = render(old)
        same = normalise(new) == normalise(old) if render is render_examples else new == old
        if not same:
            stale.append(path)
            if not args.check:
                path.write_text(new)
    for path in stale:
        print(f"{'stale' if args.check else 'rewrote'}: {path.relative_to(DOCS.parent)}")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())

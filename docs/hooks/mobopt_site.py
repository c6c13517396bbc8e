"""MkDocs hook of the documentation site: adds the files that live outside ``docs/``.

* the bundled KaTeX (``src/mobopt/core/katex/``, MIT licence included) under
  ``assets/katex/``, with a small script that typesets the ``arithmatex`` spans;
* the notebooks of ``examples/`` as pages (``notebooks/NAME.md``, converted by nbconvert's
  Markdown exporter; they are committed without outputs) and ``examples/README.md`` as
  ``notebooks/index.md``.
"""

from __future__ import annotations

from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]
KATEX = ROOT / "src" / "mobopt" / "core" / "katex"

RENDER_JS = """
document.addEventListener("DOMContentLoaded", function () {
  document.querySelectorAll(".arithmatex").forEach(function (el) {
    var tex = el.textContent.trim();
    var display = tex.startsWith("\\\\[");
    tex = tex.replace(/^\\\\[\\(\\[]/, "").replace(/\\\\[\\)\\]]$/, "");
    katex.render(tex, el, {displayMode: display, throwOnError: false});
  });
});
"""

SITE_CSS = """
table { display: block; overflow-x: auto; }
.arithmatex { overflow-x: auto; }
"""


def _notebook_markdown(path: Path) -> str:
    import nbformat
    from nbconvert import MarkdownExporter

    nb = nbformat.read(path, as_version=4)
    body, _ = MarkdownExporter().from_notebook_node(nb)
    return (
        f"*The notebook `examples/{path.name}`, shown without outputs: run it with Jupyter.*\n\n"
        + body
    )


def on_files(files, config):
    for p in sorted(KATEX.rglob("*")):
        if p.is_file() and p.name != "README.md":
            uri = "assets/katex/" + p.relative_to(KATEX).as_posix()
            files.append(File.generated(config, uri, abs_src_path=str(p)))
    files.append(File.generated(config, "assets/katex/render.js", content=RENDER_JS))
    files.append(File.generated(config, "assets/site.css", content=SITE_CSS))
    examples = ROOT / "examples"
    readme = (examples / "README.md").read_text(encoding="utf-8")
    files.append(File.generated(config, "notebooks/index.md", content=readme))
    for nb in sorted(examples.glob("*.ipynb")):
        files.append(
            File.generated(config, f"notebooks/{nb.stem}.md", content=_notebook_markdown(nb))
        )
    return files

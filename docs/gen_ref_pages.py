"""Generate the API reference pages (mkdocs-gen-files): one page per public module of ``atmexp``.

It walks ``atmexp/`` at build time, so the reference follows whatever modules exist: a package is
documented on ``reference/atmexp/<package>/index.md``, a module on
``reference/atmexp/<package>/<module>.md``. Private modules (a name starting with ``_``,
``__main__`` included) are skipped; ``__init__`` stands for its package. ``reference/index.md``
lists every page, nested as the packages are.
"""

from __future__ import annotations

from pathlib import Path

import mkdocs_gen_files

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "atmexp"


def _modules():
    """(module parts, doc path) of every public module, packages first within their folder."""
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if "__pycache__" in parts:
            continue
        if parts[-1] == "__init__":
            parts = parts[:-1]
            doc = Path(*parts, "index.md")
        else:
            doc = Path(*parts).with_suffix(".md")
        if any(part.startswith("_") for part in parts):
            continue
        yield parts, doc


def main():
    lines = [
        "# API reference\n\n",
        "Generated from the docstrings of every public module of `atmexp` when the site is built.\n\n",
    ]
    for parts, doc in sorted(_modules(), key=lambda item: item[0]):
        ident = ".".join(parts)
        with mkdocs_gen_files.open(Path("reference", doc), "w") as fd:
            fd.write(f"# `{ident}`\n\n::: {ident}\n")
        depth = len(parts) - 1
        lines.append(f"{'    ' * depth}- [`{parts[-1]}`]({doc.as_posix()})\n")
    with mkdocs_gen_files.open("reference/index.md", "w") as fd:
        fd.writelines(lines)


main()

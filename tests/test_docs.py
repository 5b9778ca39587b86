"""The documentation: the site builds in strict mode, the README stays a front door, and the docs
stand on their own (no reference to material outside the project)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README_MAX_LINES = 260
# Spelt in two parts, so that no search-and-replace over the tree rewrites them.
FORBIDDEN = ("MODEL" + ".md", "../" + "shared")


def test_mkdocs_build_is_strict_clean(tmp_path):
    """`mkdocs build --strict` (mkdocs.yml: every page, link, anchor and the API reference)."""
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1", "DISABLE_MKDOCS_2_WARNING": "true"}
    site = tmp_path / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, f"mkdocs build --strict failed:\n{proc.stderr}\n{proc.stdout}"
    assert (site / "index.html").is_file()
    assert (site / "model" / "index.html").is_file()
    assert (site / "reference" / "index.html").is_file()


def test_readme_is_short():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, f"README.md has {len(lines)} lines (at most {README_MAX_LINES})"


def test_docs_do_not_refer_outside_the_project():
    files = [ROOT / "README.md", *sorted(p for p in (ROOT / "docs").rglob("*") if p.is_file())]
    found = []
    for path in files:
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:  # images
            continue
        found += [f"{path.relative_to(ROOT)}: {word}" for word in FORBIDDEN if word in text]
    assert not found, "references outside the project:\n" + "\n".join(found)

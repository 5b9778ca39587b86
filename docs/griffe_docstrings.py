"""A griffe extension for the API reference: atmexp's reST-ish docstrings as Markdown.

The docstrings are written for reading in the source and for doctest, not in a parsed style. This
extension changes only how they render on the site (the source is untouched):

- a doctest block (``>>>`` and ``...`` lines and their expected output, up to a blank line) becomes
  a fenced ``pycon`` code block, so Markdown does not read ``>>>`` as a quote or ``x["a"]["b"]``
  as a reference link;
- a Sphinx role (``:func:`name```, ``:class:`~pkg.mod.Name```) becomes a code span of its target
  (``~`` keeping the last part only);
- a ``.. math::`` directive (its expression on the same line and/or the lines indented under it)
  becomes a fenced ``latex`` code block, shown as written;
- in prose, ``][`` (Iverson brackets such as ``[d_i = α][d_j = β]``) is escaped, so that it is not
  taken for a cross-reference.

Code spans, reST literal blocks (after a line ending in ``::``) and fenced blocks are left alone.
"""

from __future__ import annotations

import re

import griffe

_ROLE = re.compile(r":(?:py:)?[a-z]+:`~?([^`]+)`")
_CODE_SPAN = re.compile(r"(`+).+?\1")


def _role(match: re.Match) -> str:
    target = match.group(1)
    if match.group(0).split("`", 1)[1].startswith("~"):
        target = target.rsplit(".", 1)[-1]
    return f"`{target}`"


def _prose(line: str) -> str:
    """Roles to code spans and ``][`` escaped, outside the line's code spans."""
    line = _ROLE.sub(_role, line)
    out, pos = [], 0
    for span in _CODE_SPAN.finditer(line):
        out.append(line[pos : span.start()].replace("][", "]\\["))
        out.append(span.group(0))
        pos = span.end()
    out.append(line[pos:].replace("][", "]\\["))
    return "".join(out)


def markdown_of(text: str) -> str:
    """The Markdown rendering of one docstring (see the module docstring)."""
    lines = text.splitlines()
    out: list[str] = []
    i, literal, fence = 0, False, False
    while i < len(lines):
        line = lines[i]
        stripped = line.lstrip()
        indent = line[: len(line) - len(stripped)]
        if stripped.startswith("```"):
            fence = not fence
            out.append(line)
            i += 1
            continue
        if fence:
            out.append(line)
            i += 1
            continue
        if stripped.startswith(">>>"):
            if out and out[-1].strip():
                out.append("")
            out.append(f"{indent}```pycon")
            while i < len(lines) and lines[i].strip():
                out.append(lines[i])
                i += 1
            out.append(f"{indent}```")
            out.append("")
            continue
        if stripped.startswith(".. math::"):
            i = _math(lines, i, indent, out)
            continue
        if literal and stripped and len(indent) == 0:
            literal = False
        if literal:
            out.append(line)
        else:
            out.append(_prose(line))
            if stripped.endswith("::"):
                literal = True
        i += 1
    return "\n".join(out)


def _math(lines: list[str], i: int, indent: str, out: list[str]) -> int:
    """Fence the ``.. math::`` directive at line ``i``; returns the index of the line after it."""
    body = [lines[i].lstrip()[len(".. math::") :].strip()]
    j = i + 1
    while j < len(lines):
        line = lines[j]
        if line.strip() and len(line) - len(line.lstrip()) <= len(indent):
            break
        if not line.strip() and (
            j + 1 >= len(lines)
            or not lines[j + 1].strip()
            or len(lines[j + 1]) - len(lines[j + 1].lstrip()) <= len(indent)
        ):
            break
        body.append(line.strip())
        j += 1
    body = [b for b in body if b]
    if out and out[-1].strip():
        out.append("")
    out.extend([f"{indent}```latex", *(f"{indent}{b}" for b in body), f"{indent}```", ""])
    return j


class MarkdownDocstrings(griffe.Extension):
    """Rewrites every loaded object's docstring with :func:`markdown_of`."""

    def on_instance(self, *, node, obj, agent, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown_of(obj.docstring.value)

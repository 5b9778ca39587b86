"""A MkDocs hook: the generated API reference (``docs/gen_ref_pages.py``) in the site's navigation.

mkdocs.yml's nav names only ``reference/index.md``; the module pages are generated at build time
from whatever modules exist. This hook replaces that one entry by a section holding the index, the
package ``atmexp`` and, nested as the packages are, a page per module, each titled by its last
name. (mkdocs-literate-nav would do the same from a SUMMARY file; it is not a dependency.)
"""

from __future__ import annotations

from mkdocs.structure.nav import Section, _add_parent_links, _add_previous_and_next_links, _get_by_type
from mkdocs.structure.pages import Page

INDEX = "reference/index.md"
PREFIX = "reference/"


def _tree(pages: list[Page]) -> list:
    """Nested sections of the module pages: a package is a section whose first page is its index."""
    sections: dict[tuple[str, ...], Section] = {}
    top: list = []

    def section(parts: tuple[str, ...]) -> list:
        if not parts:
            return top
        if parts not in sections:
            sections[parts] = Section(parts[-1], [])
            section(parts[:-1]).append(sections[parts])
        return sections[parts].children

    for page in sorted(pages, key=lambda p: p.file.src_uri):
        parts = tuple(page.file.src_uri[len(PREFIX) : -len(".md")].split("/"))
        if parts[-1] == "index":
            parts = parts[:-1]
            page.title = parts[-1]
            section(parts).insert(0, page)
        else:
            page.title = parts[-1]
            section(parts[:-1]).append(page)
    return top


def on_nav(nav, config, files):
    entry = next((item for item in nav.items if isinstance(item, Page) and item.file.src_uri == INDEX), None)
    if entry is None:
        return nav
    modules = [
        f.page
        for f in files.documentation_pages()
        if f.src_uri.startswith(PREFIX) and f.src_uri != INDEX and f.page is not None
    ]
    reference = Section(entry.title or "API reference", [entry, *_tree(modules)])
    nav.items[nav.items.index(entry)] = reference
    _add_parent_links(nav.items)
    nav.pages = _get_by_type(nav.items, Page)
    _add_previous_and_next_links(nav.pages)
    return nav

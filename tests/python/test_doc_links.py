"""Every relative link of README.md and docs/*.md leads to a file of the repository, and
every plain-text mention of a docs/ page names one that exists.

    /usr/bin/python3 -m pytest tests/python/test_doc_links.py
"""

import pathlib
import re

REPO = pathlib.Path(__file__).resolve().parents[2]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md")),
         *sorted((REPO / "viewer").glob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
MENTION = re.compile(r"(?<![\w/.])docs/[\w.-]+\.md")


def links(page):
    for m in LINK.finditer(page.read_text(encoding="utf-8")):
        target = m.group(1)
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue  # a URL or an anchor of the page itself
        yield target.split("#", 1)[0]


def test_relative_links_lead_to_files():
    missing = [f"{p.relative_to(REPO)}: {t}" for p in PAGES for t in links(p)
               if t and not (p.parent / t).exists()]
    assert not missing, "\n".join(missing)


SOURCES = [f for d in ("src", "include", "apps", "python", "scenarios", "sweeps", "bench",
                        "examples", "scripts")
           for f in sorted((REPO / d).rglob("*")) if f.is_file() and f.suffix in
           (".cpp", ".hpp", ".h", ".py", ".yaml", ".ts", ".js", ".html", ".sh", "")]


def test_mentioned_docs_pages_exist():
    # Pages are named as docs/x.md in the pages and in the code's comments.
    missing = [f"{p.relative_to(REPO)}: {m}" for p in PAGES + SOURCES
               for m in MENTION.findall(p.read_text(encoding="utf-8", errors="replace"))
               if not (REPO / m).exists()]
    assert not missing, "\n".join(missing)


def test_the_checker_sees_a_broken_link(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("see [the model](nowhere.md#x) and [web](https://example.org) [here](#a)\n")
    assert list(links(page)) == ["nowhere.md"]

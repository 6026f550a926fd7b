#!/usr/bin/env python3
"""The repository's documentation points only at things the repository has.

Checks, over the source tree (no build needed, no network):
  1. every relative link and image in README.md and docs/**/*.md resolves to an existing file or
     folder, and a #fragment on a Markdown target names one of its headings;
  2. every mention of a docs/ page anywhere in the sources (comments, scripts, docs) names a page
     that exists, and where the mention names a section (docs/numerics.md, "Ray offsets") the page
     has a heading that begins with it;
  3. nothing cites the private brief that lived outside the repository.
Prints every problem with file and line; exit status 1 if there is any.

  check_docs.py --source REPO
"""
import argparse
import os
import re
import sys

TEXT_SUFFIXES = (".h", ".cpp", ".hpp", ".in", ".md", ".py", ".sh", ".txt", ".cmake", ".yaml", ".yml",
                 ".json", ".toml", ".dict", ".supp")
TEXT_NAMES = ("Dockerfile", "run", ".dockerignore", ".gitignore")
SKIP_DIRS = {".git", "out", "venv", "node_modules", "__pycache__"}

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
DOCS_MENTION = re.compile(r"(?<![\w./-])docs/([\w./-]+?\.md)\)?(?:, \"([^\"]+)\"|, '([^']+)')?")
# Assembled so that this file does not match itself.
BRIEF = re.compile("(?:" + "|".join(["\\.\\./" + "shared/", "shared/" + "NUMERICS", "shared/" + "scene-format",
                                      "shared/" + "ARCHITECTURE"]) + ")")


def slug(heading):
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def headings(path, cache={}):
    if path not in cache:
        titles = []
        in_code = False
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.startswith("```"):
                    in_code = not in_code
                elif not in_code and re.match(r"#{1,6} ", line):
                    titles.append(line.lstrip("#").strip())
        cache[path] = titles
    return cache[path]


def plain(title):
    return title.replace("`", "").lower()


def source_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        dirnames[:] = sorted(d for d in dirnames
                             if d not in SKIP_DIRS and not d.startswith("build")
                             and not (d.startswith(".") and d != ".ci")
                             and not (rel == "tests" and d == "data"))
        for name in sorted(filenames):
            if name.endswith(TEXT_SUFFIXES) or name in TEXT_NAMES:
                yield os.path.join(dirpath, name)


def markdown_pages(root):
    yield os.path.join(root, "README.md")
    for dirpath, dirnames, filenames in os.walk(os.path.join(root, "docs")):
        dirnames.sort()
        for name in sorted(filenames):
            if name.endswith(".md"):
                yield os.path.join(dirpath, name)


def check_links(root, problems):
    count = 0
    for page in markdown_pages(root):
        in_code = False
        with open(page, encoding="utf-8") as f:
            lines = f.read().splitlines()
        for n, line in enumerate(lines, 1):
            if line.startswith("```"):
                in_code = not in_code
                continue
            if in_code:
                continue
            for m in LINK.finditer(line):
                target = m.group(1)
                if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                    continue
                count += 1
                where = "%s:%d" % (os.path.relpath(page, root), n)
                path, _, fragment = target.partition("#")
                resolved = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
                if not os.path.exists(resolved):
                    problems.append("%s: link %s: no such file %s" % (where, target, os.path.relpath(resolved, root)))
                    continue
                if fragment and resolved.endswith(".md"):
                    if fragment not in [slug(h) for h in headings(resolved)]:
                        problems.append("%s: link %s: %s has no heading #%s" %
                                        (where, target, os.path.relpath(resolved, root), fragment))
    return count


def check_mentions(root, problems):
    count = 0
    for path in source_files(root):
        try:
            with open(path, encoding="utf-8") as f:
                lines = f.read().splitlines()
        except UnicodeDecodeError:
            continue
        rel = os.path.relpath(path, root)
        for n, line in enumerate(lines, 1):
            where = "%s:%d" % (rel, n)
            if BRIEF.search(line):
                problems.append("%s: cites a file outside the repository: %s" % (where, line.strip()))
            for m in DOCS_MENTION.finditer(line):
                count += 1
                page = os.path.join(root, "docs", m.group(1))
                if not os.path.isfile(page):
                    problems.append("%s: docs/%s does not exist" % (where, m.group(1)))
                    continue
                section = m.group(2) or m.group(3)
                if section and not any(plain(h).startswith(plain(section)) for h in headings(page)):
                    problems.append("%s: docs/%s has no section \"%s\"" % (where, m.group(1), section))
    return count


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--source", default=os.path.join(os.path.dirname(__file__), "..", ".."),
                        help="the repository (default: this file's)")
    root = os.path.abspath(parser.parse_args().source)
    problems = []
    links = check_links(root, problems)
    mentions = check_mentions(root, problems)
    for p in problems:
        print(p)
    print("%d relative links, %d mentions of docs/ pages checked; %d problems" % (links, mentions, len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())

"""The ``--help`` texts of ``pb-bench``: module docstrings (reST) rendered as plain text.

The commands' descriptions are their modules' docstrings, written in reST for the code's
readers. A terminal shows them through :func:`plain_text`, which keeps the words and
drops the markup: inline literals and strong emphasis lose their double backquotes and
double stars, a role such as the one naming a module keeps only its target (the last
dotted name when the target starts with a tilde, as Sphinx shows it), and a paragraph's
closing double colon becomes one colon. Paragraphs and list items (nested ones too) are
filled to the width given; an indented block (a literal block, a usage line) is kept as
it is. The result is meant for ``argparse.RawDescriptionHelpFormatter``, which prints it
unchanged.
"""

from __future__ import annotations

import inspect
import re
import shutil
import textwrap

_STRONG = re.compile(r"\*\*(.+?)\*\*", re.DOTALL)
_ROLE = re.compile(r":[a-z]+(?::[a-z]+)?:`(~?)([^`]+)`")
_LITERAL = re.compile(r"``(.+?)``", re.DOTALL)
_INTERPRETED = re.compile(r"`([^`]+)`")
_LIST_ITEM = re.compile(r"^(\s*)([-*+]|\d+[.)])\s+(.*)$")


def help_width() -> int:
    """The width argparse fills its own help to (the terminal's, less 2), at most 100."""
    return min(shutil.get_terminal_size().columns - 2, 100)


def plain_text(rest: str, width: int | None = None) -> str:
    """``rest`` (a docstring) as plain text filled to ``width`` (module docstring)."""
    width = help_width() if width is None else width
    blocks = re.split(r"\n\s*\n", inspect.cleandoc(rest))
    rendered = []
    literal_next = False
    for block in blocks:
        lines = block.splitlines()
        indented = lines[0][:1].isspace() and not _LIST_ITEM.match(lines[0])
        if literal_next or indented:
            rendered.append(block)
            literal_next = False
            continue
        literal_next = block.endswith("::")
        if literal_next:  # "text::" shows "text:", and "text ::" shows "text"
            body = block[:-2]
            block = body.rstrip() if body[-1:].isspace() else body + ":"
        rendered.append(_fill(_inline(block).splitlines(), width))
    return "\n\n".join(text for text in rendered if text.strip())


def _inline(text: str) -> str:
    text = _STRONG.sub(r"\1", text)
    text = _ROLE.sub(lambda m: m[2].rsplit(".", 1)[-1] if m[1] else m[2], text)
    text = _LITERAL.sub(r"\1", text)
    return _INTERPRETED.sub(r"\1", text)


def _fill(lines: list[str], width: int) -> str:
    """Paragraphs and (nested) list items, each filled to ``width``."""
    items: list[tuple[int, str, list[str]]] = []
    for line in lines:
        item = _LIST_ITEM.match(line)
        if item:
            items.append((len(item[1]), item[2] + " ", [item[3]]))
        elif items:
            items[-1][2].append(line.strip())
        else:
            items.append((len(line) - len(line.lstrip()), "", [line.strip()]))
    return "\n".join(
        textwrap.fill(
            " ".join(words), width, initial_indent=" " * indent + marker,
            subsequent_indent=" " * (indent + len(marker)), break_long_words=False,
            break_on_hyphens=False,
        )
        for indent, marker, words in items
    )

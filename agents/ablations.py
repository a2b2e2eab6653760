"""Ablations of the action-map team: the paper's claims (spec §11) as matches.

Also home of :func:`write_section`, which (re)writes one generated section of a
markdown file between ``<!-- BEGIN generated:KEY -->`` and ``<!-- END generated:KEY -->``
and leaves the hand-written rest alone (``docs/results.md``).
"""

from __future__ import annotations

from pathlib import Path


def write_section(path: str | Path, key: str, text: str) -> None:
    """Replace (or append) the generated section ``key`` of the markdown file ``path``."""
    path = Path(path)
    begin, end = f"<!-- BEGIN generated:{key} -->", f"<!-- END generated:{key} -->"
    old = path.read_text() if path.is_file() else ""
    block = f"{begin}\n{text.rstrip()}\n{end}"
    if begin in old and end in old:
        head, rest = old.split(begin, 1)
        _, tail = rest.split(end, 1)
        new = head + block + tail
    else:
        new = (old.rstrip() + "\n\n" if old.strip() else "") + block + "\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(new)


__all__ = ["write_section"]

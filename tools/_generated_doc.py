"""Write a generated document, or (``--check``) say that the committed one is not current."""

from __future__ import annotations

import sys
from pathlib import Path


def write_or_check(out: Path, text: str, argv: list[str], script: str) -> int:
    """With ``--check`` in ``argv``: 0 if ``out`` holds ``text``, else 1 with a line naming
    ``script``; otherwise write ``text`` to ``out``. Returns the exit status."""
    if "--check" in argv:
        if not out.exists() or out.read_text() != text:
            print(f"{out} is not current: run python {script}", file=sys.stderr)
            return 1
        return 0
    out.write_text(text)
    print(f"wrote {out}")
    return 0

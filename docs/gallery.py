"""Makes the gallery's pictures: runs each Python block of docs/gallery.md and saves the
`picture` it leaves as the image the next ![...](gallery/NAME.png) line names.

    python docs/gallery.py      # from the checkout's root; make docs runs it"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import shapekit

DOCS = Path(__file__).resolve().parent
BLOCK = re.compile(r"```python\n(.*?)```\s*!\[[^\]]*\]\(gallery/([\w-]+\.png)\)", flags=re.S)


def blocks(text: str) -> list[tuple[str, str]]:
    """The (source, image name) pairs of a gallery page, in order."""
    return [(match[1], match[2]) for match in BLOCK.finditer(text)]


def main() -> int:
    out = DOCS / "gallery"
    out.mkdir(exist_ok=True)
    pairs = blocks((DOCS / "gallery.md").read_text())
    for source, name in pairs:
        namespace: dict = {}
        exec(compile(source, f"docs/gallery.md ({name})", "exec"), namespace)
        shapekit.save_png(out / name, namespace["picture"])
    print(f"{len(pairs)} gallery pictures in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

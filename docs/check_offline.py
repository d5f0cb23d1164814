"""Checks that a built site needs no network: no page loads a script, style sheet, font, image or
frame from another host (links to other sites are fine; they are only followed when clicked).

    python docs/check_offline.py build/site      # make docs runs it after mkdocs build"""

from __future__ import annotations

import re
import sys
from pathlib import Path

# Attributes that make a browser fetch at once, and CSS url(...) / @import.
LOADS = re.compile(
    r"<(script|img|iframe|source|video|audio|link)\b[^>]*?\b(src|href|srcset)=[\"']((?:https?:)?//[^\"']+)", flags=re.I
)
CSS_URL = re.compile(r"(?:url\(|@import\s+)[\"']?((?:https?:)?//[^\"')\s]+)", flags=re.I)


def external_loads(site: Path) -> list[str]:
    """`file: address` for every resource a page or style sheet of the site loads from elsewhere."""
    found = []
    for path in sorted(site.rglob("*")):
        if path.suffix == ".html":
            for match in LOADS.finditer(path.read_text(errors="replace")):
                if match[1].lower() == "link" and not re.search(
                    r"rel=[\"']?(stylesheet|icon|preload|modulepreload)", match[0], flags=re.I
                ):
                    continue
                found.append(f"{path.relative_to(site)}: {match[3]}")
        elif path.suffix == ".css":
            found += [f"{path.relative_to(site)}: {m[1]}" for m in CSS_URL.finditer(path.read_text(errors="replace"))]
    return found


def main(argv: list[str]) -> int:
    site = Path(argv[1] if len(argv) > 1 else "build/site")
    if not (site / "index.html").is_file():
        print(f"{site}: no built site (run make docs)", file=sys.stderr)
        return 2
    found = external_loads(site)
    for line in found:
        print(f"loads from the network: {line}", file=sys.stderr)
    print(f"{site}: {'no' if not found else len(found)} resources loaded from other hosts")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

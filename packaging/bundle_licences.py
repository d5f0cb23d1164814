"""Add the licence of every library auditwheel bundled into a wheel (`make wheel`).

auditwheel copies the Debian libraries the extensions link into ``shapekit.libs/`` under
hashed names. Each of them ships under its own licence, which must travel with it: this script
finds the Debian package that installed each library (``dpkg -S``), copies that package's
``/usr/share/doc/<package>/copyright`` into the wheel's ``.dist-info/licenses/bundled/`` and
writes ``INDEX.txt`` there (one line per bundled file: file, Debian package, copyright file).

Usage: python packaging/bundle_licences.py WHEEL   (the wheel is rewritten in place)
"""

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def debian_package(library: str) -> str:
    """The Debian package that installed the system copy of a bundled library."""
    original = re.sub(r"-[0-9a-f]{8}(?=[.-])", "", library, count=1)
    found = subprocess.run(["dpkg", "-S", f"*/{original}"], capture_output=True, text=True)
    if found.returncode != 0 or not found.stdout.strip():
        raise SystemExit(f"bundle_licences: no Debian package installed {original} (bundled as {library})")
    return found.stdout.splitlines()[0].split(":")[0]


def main(wheel: Path) -> None:
    with tempfile.TemporaryDirectory() as scratch:
        subprocess.run(
            [sys.executable, "-m", "wheel", "unpack", "-d", scratch, str(wheel)], check=True, stdout=subprocess.DEVNULL
        )
        root = next(Path(scratch).iterdir())
        libraries = sorted(p.name for p in (root / "shapekit.libs").iterdir())
        target = next(root.glob("*.dist-info")) / "licenses" / "bundled"
        target.mkdir(parents=True, exist_ok=True)
        lines = []
        for library in libraries:
            package = debian_package(library)
            copyright_file = (Path("/usr/share/doc") / package / "copyright").resolve()
            if not copyright_file.is_file():
                raise SystemExit(f"bundle_licences: {package} (for {library}) has no {copyright_file}")
            shutil.copyfile(copyright_file, target / f"{package}.copyright")
            lines.append(f"{library}\t{package}\t{package}.copyright")
        (target / "INDEX.txt").write_text("\n".join(lines) + "\n")
        wheel.unlink()
        subprocess.run(
            [sys.executable, "-m", "wheel", "pack", "-d", str(wheel.parent), str(root)],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    print(f"{wheel.name}: licences of {len(libraries)} bundled libraries added")


if __name__ == "__main__":
    main(Path(sys.argv[1]))

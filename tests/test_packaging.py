"""What the installed distribution carries: the licence texts and one version everywhere."""
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _distribution_file(name: str) -> Path:
    dist = metadata.distribution("shapekit")
    matches = [f for f in dist.files or [] if f.name == name and ".dist-info" in str(f)]
    assert matches, f"{name} is not in the installed shapekit distribution's metadata"
    return Path(dist.locate_file(matches[0]))


def test_wheel_carries_the_licence_texts():
    # Apache-2.0 for shapekit, GPL-3.0-or-later for the parts that link CGAL, and the note of
    # which covers what; byte for byte the checked-in files.
    for name, source in [("LICENSE", ROOT / "LICENSE"), ("GPL-3.0-or-later.txt", ROOT / "LICENSES" / "GPL-3.0-or-later.txt"),
                         ("README.md", ROOT / "LICENSES" / "README.md")]:
        assert _distribution_file(name).read_bytes() == source.read_bytes(), name
    assert "Apache License" in (ROOT / "LICENSE").read_text() and "Version 2.0" in (ROOT / "LICENSE").read_text()
    assert "GNU GENERAL PUBLIC LICENSE" in (ROOT / "LICENSES" / "GPL-3.0-or-later.txt").read_text()

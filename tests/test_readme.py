"""Every code block of README.md and of the documentation site (docs/**/*.md) runs as written.

Python blocks are executed (their asserts are the checks, and a comment after a print that
starts with values must agree with what it prints); `sh` blocks that call the `shapekit`
command are run through `shapekit.cli.main` in a scratch folder holding a copy of tests/data;
the other languages (the set-up commands, CMake and C++ snippets) are checked to be declared, so
that a block in an undeclared language cannot slip past these tests."""

import ast
import importlib.util
import io
import math
import os
import re
import shlex
import shutil
import signal
import tokenize
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
FENCE = re.compile(r"^```([\w+-]*)\n(.*?)^```", flags=re.S | re.M)
# Languages a page may show without this file running them: make targets (CI runs them),
# CMake and C++ (tests/test_cpp_consumer.py builds the same consumer code) and plain text.
SHOWN_ONLY = {"cmake", "cpp", "text"}


def _blocks(language):
    found = []
    for page in PAGES:
        for number, match in enumerate(FENCE.finditer(page.read_text()), 1):
            if match[1] == language:
                found.append(pytest.param(match[2], id=f"{page.relative_to(ROOT)}:{number}"))
    return found


PYTHON = _blocks("python")
SHELL = _blocks("sh")


def _load_script(name):
    spec = importlib.util.spec_from_file_location(f"docs_{name}", ROOT / "docs" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_pages_have_examples():
    assert len(PYTHON) >= 40
    for page in PAGES[1:]:
        # A title of its own, or the included file's (benchmarks/README.md).
        assert page.read_text().startswith(("# ", '--8<-- "')), f"{page.name} has no title"


def test_every_block_declares_a_known_language():
    for page in PAGES:
        for match in FENCE.finditer(page.read_text()):
            assert match[1] in {"python", "sh"} | SHOWN_ONLY, f"{page.name}: a ``` block in {match[1]!r}"


# A comment after a print(...) that starts with numbers (or True/False) states what it prints:
# "# 2 4: the coarsest level" claims the output's first numbers are 2 and 4.
_TOKEN = re.compile(r"-?(?:\d+\.?\d*(?:e[-+]?\d+)?|\.\d+)|inf|nan|True|False", flags=re.I)
_SKIP = re.compile(r"[\s\[\](),]*")


def _leading_values(text):
    """The numbers and booleans `text` starts with (brackets, commas and spaces between them)."""
    values, at = [], 0
    while True:
        at = _SKIP.match(text, at).end()
        match = _TOKEN.match(text, at)
        if not match or (match.end() < len(text) and (text[match.end()].isalnum() or text[match.end()] == "_")):
            return values
        values.append(match[0])
        at = match.end()


def _agrees(claimed, printed):
    """A claimed value matches a printed one to the claimed value's last digit."""
    if claimed in ("True", "False") or printed in ("True", "False"):
        return claimed == printed
    a, b = float(claimed), float(printed)
    if math.isinf(a) or math.isnan(a):
        return a == b or (math.isnan(a) and math.isnan(b))
    mantissa = claimed.lower().split("e")[0]
    digits = len(mantissa.split(".")[1]) if "." in mantissa else 0
    scale = 10.0 ** int(claimed.lower().split("e")[1]) if "e" in claimed.lower() else 1.0
    return abs(a - b) <= 0.5 * 10.0**-digits * scale * (1 + 1e-9)


class _RecordPrints(ast.NodeTransformer):
    """print(...) statements become calls that print and note the text under their end line."""

    def visit_Expr(self, node):
        call = node.value
        if isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and call.func.id == "print":
            call.args.insert(0, ast.Constant(node.end_lineno))
            call.func = ast.Name("__print_at__", ast.Load())
        return node


def _run_checking_comments(source, name):
    printed = {}

    def print_at(line, *args, **kwargs):
        text = " ".join(str(a) for a in args)
        printed.setdefault(line, []).append(text)
        print(text, **{k: v for k, v in kwargs.items() if k != "sep"})

    tree = ast.fix_missing_locations(_RecordPrints().visit(ast.parse(source)))
    namespace = {"__print_at__": print_at}
    exec(compile(tree, name, "exec"), namespace)
    comments = {
        token.start[0]: token.string.lstrip("#").strip()
        for token in tokenize.generate_tokens(io.StringIO(source).readline)
        if token.type == tokenize.COMMENT
    }
    for line, texts in printed.items():
        claimed = _leading_values(comments.get(line, ""))
        if not claimed or len(texts) != 1:
            continue
        values = _TOKEN.findall(texts[0])
        assert len(values) >= len(claimed) and all(map(_agrees, claimed, values)), (
            f"{name}, line {line}: the comment says {comments[line]!r} but it prints {texts[0]!r}"
        )
    return namespace


def test_comment_check_reads_claims():
    assert _leading_values("2 4: the coarsest level") == ["2", "4"]
    assert _leading_values("[3.1 inf] [ 2 -1]: the cap") == ["3.1", "inf", "2", "-1"]
    assert _leading_values("(256, 256, 3) uint8") == ["256", "256", "3"]
    assert _leading_values("3F = 2E") == [] and _leading_values("Mesh(8 vertices)") == []
    assert _agrees("3.1", "3.0999999") and _agrees("1.1547", "1.15470054") and _agrees("0.", "1.1e-18")
    assert not _agrees("3", "2") and not _agrees("0.14", "0.16") and not _agrees("True", "False")
    with pytest.raises(AssertionError, match="the comment says '3 4"):
        _run_checking_comments("print(2, 4)   # 3 4: wrong\n", "example")
    _run_checking_comments("for i in range(2):\n    print(i)   # 0, then 1\nprint([1.5, 2])   # [1.5, 2]\n", "example")


@pytest.mark.parametrize("source", PYTHON)
def test_python_example_runs(source, request):
    # The Ctrl-C example needs Python's SIGINT handler: a test run started in the background of a
    # non-interactive shell inherits SIGINT ignored, which Python keeps, and the call never stops.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        namespace = _run_checking_comments(source, request.node.callspec.id)
    finally:
        signal.signal(signal.SIGINT, previous)
    if request.node.callspec.id.startswith("docs/gallery.md"):
        # docs/gallery.py saves what each gallery block leaves in `picture`.
        picture = namespace["picture"]
        assert picture.dtype == np.uint8 and picture.ndim == 3 and picture.shape[2] == 3, picture.shape
        assert picture.min() < picture.max(), "a blank picture"


def test_gallery_pairs_every_block_with_a_picture():
    gallery = _load_script("gallery")
    text = (ROOT / "docs" / "gallery.md").read_text()
    pairs = gallery.blocks(text)
    assert len(pairs) == text.count("```python") >= 6
    assert len({name for _, name in pairs}) == len(pairs)


def test_offline_check_finds_what_a_page_would_fetch(tmp_path):
    check = _load_script("check_offline")
    (tmp_path / "index.html").write_text(
        '<link rel="stylesheet" href="https://fonts.example.org/css?family=Roboto">'
        '<script src="//cdn.example.org/x.js"></script><a href="https://example.org/paper.pdf">a paper</a>'
        '<img src="images/local.png">'
    )
    (tmp_path / "style.css").write_text("@font-face { src: url(https://fonts.example.org/r.woff2) }")
    assert sorted(check.external_loads(tmp_path)) == [
        "index.html: //cdn.example.org/x.js",
        "index.html: https://fonts.example.org/css?family=Roboto",
        "style.css: https://fonts.example.org/r.woff2",
    ]
    assert check.main(["check", str(tmp_path)]) == 1


def test_every_public_module_has_an_api_page():
    import shapekit

    modules = {name for name in shapekit.__all__ if isinstance(getattr(shapekit, name), type(shapekit))}
    modules |= {p.stem for p in (ROOT / "python" / "shapekit").glob("*.py") if not p.stem.startswith("_")}
    modules |= {
        p.parent.name for p in (ROOT / "python" / "shapekit").glob("*/__init__.py") if not p.parent.name.startswith("_")
    }
    pages = {p.stem for p in (ROOT / "docs" / "api").glob("*.md")}
    assert modules - {"__main__"} <= pages, sorted(modules - pages)
    nav = (ROOT / "mkdocs.yml").read_text()
    for page in pages:
        assert f"api/{page}.md" in nav, f"docs/api/{page}.md is not in mkdocs.yml's nav"
    for page in (ROOT / "docs").glob("*.md"):
        assert f" {page.name}" in nav, f"docs/{page.name} is not in mkdocs.yml's nav"


def test_rendering_api_page_lists_every_class_and_function():
    from shapekit import rendering

    page = (ROOT / "docs" / "api" / "rendering.md").read_text()
    listed = set(re.findall(r"^ +- (\w+)$", page, re.M))
    public = {name for name in rendering.__all__ if callable(getattr(rendering, name))}
    assert public <= listed, sorted(public - listed)
    assert all(hasattr(rendering, name) for name in listed), sorted(n for n in listed if not hasattr(rendering, n))


def _shapekit_commands(source):
    """The `shapekit ...` lines of a shell block, comments and continuation lines joined."""
    commands = []
    for line in source.replace("\\\n", " ").splitlines():
        words = shlex.split(line, comments=True)
        if ">" in words:  # output redirected to a file: the command is what is tested
            words = words[: words.index(">")]
        if words and words[0] == "shapekit":
            commands.append(words[1:])
    return commands


@pytest.mark.parametrize("source", SHELL)
def test_shell_example_runs(source, tmp_path, monkeypatch):
    from shapekit.cli import main

    commands = _shapekit_commands(source)
    if not commands:
        # Set-up blocks: the make targets CI itself runs.
        assert all(line.startswith(("make ", "#")) or not line.strip() for line in source.splitlines()), source
        return
    shutil.copytree(ROOT / "tests" / "data", tmp_path / "tests" / "data")
    monkeypatch.chdir(tmp_path)
    for words in commands:
        if "--scheduler" in words:  # a cluster address the example names: run it on local processes
            at = words.index("--scheduler")
            words = words[:at] + words[at + 2 :]
        assert main(words) == 0, shlex.join(["shapekit", *words])
    assert os.getcwd() == str(tmp_path)

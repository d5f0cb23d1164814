# The checks of `make lint`, on the staged files. Local hooks use the tools `make lint` installs
# into .venv (ruff, codespell) and Debian's clang-format, so the versions agree with CI:
#   make lint && .venv/bin/pip install pre-commit && .venv/bin/pre-commit install
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: codespell
        name: codespell
        entry: .venv/bin/codespell
        language: system
        types: [text]
        exclude: ^(LICENSE|LICENSES/|tests/data/)
      - id: ruff-format
        name: ruff format
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: clang-format
        name: clang-format
        entry: clang-format --dry-run --Werror
        language: system
        types_or: [c++, c]

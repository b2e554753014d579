# pre-commit hooks: the same checks as `make lint` and `make type`, with the venv's tools
# (make venv first).  Install with `.venv/bin/pip install pre-commit && pre-commit install`.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format --check
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: mypy
        name: mypy
        # the whole configured set (pyproject.toml [tool.mypy] files), not just the staged files
        entry: .venv/bin/mypy
        language: system
        types_or: [python, pyi]
        pass_filenames: false

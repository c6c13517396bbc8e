# pre-commit install   (once per clone; the tools come from `pip install -e ".[dev]"`)
# The hooks run the installed ruff and mypy, with the settings of pyproject.toml, so that a commit
# is checked exactly as .ci/run checks it.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --fix
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format
        language: system
        types: [python]
      - id: mypy
        name: mypy
        # the checked files are listed in [tool.mypy] of pyproject.toml: check them all, once
        entry: python -m mypy
        language: system
        types: [python]
        pass_filenames: false

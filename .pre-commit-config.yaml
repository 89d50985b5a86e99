# pre-commit install   (after python -m pip install -e '.[test,dev]')
# The hooks run the ruff and mypy of the project's environment (pinned in pyproject.toml's
# dev extra), so they agree with .ci/run and need no download of their own.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types: [python]
      - id: ruff-format
        name: ruff format
        entry: ruff format --check --force-exclude
        language: system
        types: [python]
      - id: mypy
        name: mypy -p spherebench (.ci/typecheck)
        entry: bash .ci/typecheck
        language: system
        types: [python]
        pass_filenames: false

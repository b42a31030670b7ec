# The checks CI runs (CONTRIBUTING.md): ruff lint, ruff format, mypy, with the settings in pyproject.toml.
# They run the project's own tools from .venv (`pip install -e ".[dev]"`), so a commit is checked with
# exactly the versions CI installs, and no hook repository has to be fetched.
#   .venv/bin/pre-commit install            # once
#   .venv/bin/pre-commit run --all-files    # by hand
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: .venv/bin/ruff check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: ruff-format
        name: ruff format --check
        entry: .venv/bin/ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: mypy
        name: mypy (slipkit, settings in pyproject.toml)
        entry: .venv/bin/mypy
        language: system
        types: [python]
        pass_filenames: false        # always the configured files (slipkit/), as CI
        require_serial: true
  - repo: meta
    hooks:
      - id: check-useless-excludes

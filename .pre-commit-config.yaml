# The same lint as CI (.ci/run): `pip install pre-commit && pre-commit install`.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, jupyter]
      - id: ruff-format
        name: ruff format --check
        entry: ruff format --check --force-exclude
        language: system
        types_or: [python, jupyter]
      - id: notebooks-clean
        name: notebooks committed without outputs
        entry: pytest -q tests/test_notebook_hygiene.py
        language: system
        pass_filenames: false
        files: \.ipynb$

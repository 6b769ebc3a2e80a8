# Read the Docs: the user guide and the API reference (docs/conf.py), warnings as errors,
# as tests/test_docs.py builds it.
version: 2
build:
  os: ubuntu-24.04
  tools:
    python: "3.11"
python:
  install:
    - method: pip
      path: .
      extra_requirements:
        - docs
sphinx:
  configuration: docs/conf.py
  fail_on_warning: true

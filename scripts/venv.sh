# Sourced: make and activate the project's virtual environment with what the build and
# the tests need: requirements-dev.txt (numpy, pytest, maturin, scipy for reference values,
# dask and distributed for the cluster tests, ruff and mypy at pinned versions). It is
# installed again whenever that file changes (a copy in .venv is compared with it).
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
. .venv/bin/activate
if ! cmp -s requirements-dev.txt .venv/requirements-dev.txt; then
  python -m pip install --quiet --upgrade pip
  python -m pip install --quiet -r requirements-dev.txt
  cp requirements-dev.txt .venv/requirements-dev.txt
fi

# Sourced: make and activate the project's virtual environment with what the build and
# the tests need (numpy, pytest, maturin, scipy for reference values).
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
. .venv/bin/activate
if ! python -c "import numpy, pytest, scipy, maturin" >/dev/null 2>&1; then
  python -m pip install --quiet --upgrade pip
  python -m pip install --quiet "numpy>=1.21" "pytest>=7" "scipy>=1.9" "maturin>=1.5,<2" "matplotlib>=3.5"
fi

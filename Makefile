# The two commands of the README: `make demo` runs the main job, `make test` runs all tests.
.PHONY: demo test bench python

demo:
	cargo run --release -p montelux-cli -- demo

test:
	bash scripts/test.sh

python:
	bash -c '. scripts/venv.sh && maturin develop --release'

bench:
	bash benches/run.sh

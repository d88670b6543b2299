# The two commands of the README: `make render` runs the main job (the built-in Cornell box
# to cornell-box.exr and cornell-box.png), `make test` runs all tests.
.PHONY: render demo test bench python

render:
	cargo run --release -p montelux-cli -- render -o cornell-box.exr

demo:
	cargo run --release -p montelux-cli -- demo

test:
	bash scripts/test.sh

python:
	bash -c '. scripts/venv.sh && maturin develop --release'

bench:
	bash benches/run.sh
bench-render: ; bash benches/render.sh

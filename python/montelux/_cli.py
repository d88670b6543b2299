"""The ``montelux`` command that ``pip install montelux`` puts on PATH: the Rust command line
itself, with the same subcommands and flags as the binary built by ``cargo install --path
crates/montelux-cli``, plus what needs Python: ``render --scheduler ADDRESS`` (a render on a
Dask cluster) and ``montelux worker ADDRESS`` (a Dask worker for it, ``dask worker``'s
options)."""

import sys

from ._core import _cli_main


def worker(argv: list[str]) -> None:
    """``montelux worker ADDRESS [dask worker options]``: run a Dask worker in this Python."""
    if not argv or argv[0] in ("-h", "--help"):
        print(
            "usage: montelux worker tcp://host:8786 [--nthreads N] [...]\n\n"
            "A Dask worker (the options of `dask worker`) for `montelux render --scheduler` and "
            "`ml.render(client=...)`; it needs `pip install montelux[distributed]`."
        )
        sys.exit(0 if argv else 2)
    try:
        from distributed.cli.dask_worker import main as dask_worker
    except ImportError:
        print(
            "error: montelux worker needs Dask's distributed scheduler: pip install montelux[distributed]",
            file=sys.stderr,
        )
        sys.exit(2)
    sys.argv = ["montelux worker", *argv]
    dask_worker()


def main() -> None:
    """Run ``montelux`` with this process's arguments and exit with its status."""
    if sys.argv[1:2] == ["worker"]:
        worker(sys.argv[2:])
        return
    sys.exit(_cli_main(["montelux", *sys.argv[1:]]))


if __name__ == "__main__":
    main()

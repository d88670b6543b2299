"""The ``montelux`` command that ``pip install montelux`` puts on PATH: the Rust command line
itself, with the same subcommands and flags as the binary built by ``cargo install --path
crates/montelux-cli``."""

import sys

from ._core import _cli_main


def main() -> None:
    """Run ``montelux`` with this process's arguments and exit with its status."""
    sys.exit(_cli_main(["montelux", *sys.argv[1:]]))


if __name__ == "__main__":
    main()

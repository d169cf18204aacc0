"""`python -m pursuit_mj.study STUDY.toml --out DIR ...`: the noise-study command on its own
(the same arguments as `pursuit-mj noise-study`)."""

import argparse
import os
import sys

from pursuit_mj.study import command


def main(argv=None):
    parser = command.add_arguments(argparse.ArgumentParser(
        prog="python -m pursuit_mj.study", description=command.DESCRIPTION))
    args = parser.parse_args(argv)
    try:
        return command.from_args(args)
    except KeyboardInterrupt:
        print(f"{parser.prog}: interrupted; run it again to resume", file=sys.stderr)
        return 130
    except (ValueError, RuntimeError, OSError) as error:
        if os.environ.get("PURSUIT_MJ_DEBUG"):
            raise
        print(f"{parser.prog}: error: {str(error).splitlines()[0]}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

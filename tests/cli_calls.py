"""Calling the `pursuit-mj` command in-process, as the CLI tests do."""

from pursuit_mj import cli


def status(argv):
    """cli.main's exit status, an argparse error's included."""
    try:
        return cli.main(argv)
    except SystemExit as exit_:
        return exit_.code


def one_error_line(capsys):
    """The one non-blank line the command wrote to stderr (fails if there are more)."""
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1, err
    return err[0]

"""``python -m errbudget``: the same as the ``errbudget`` command."""

if __name__ == "__main__":  # pragma: no cover
    from . import _io

    # before the command line's imports (click, numpy: most of the start-up): from here a SIGINT, SIGTERM or
    # SIGHUP is recorded and stops the command as soon as it starts (exit status 128 + N, errbudget.cli)
    _io.sticky_signals(hold=True)
    from .cli import main

    main(prog_name="errbudget")

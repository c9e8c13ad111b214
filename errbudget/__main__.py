"""``python -m errbudget``: the same as the ``errbudget`` command."""
from .cli import main

if __name__ == "__main__":  # pragma: no cover
    main(prog_name="errbudget")

"""Subcommands of the ``airship-gym`` console script (one module each)."""

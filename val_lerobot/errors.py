"""Errors a user can cause and fix; CLIs print them as one line and exit with status 2."""


class UserError(RuntimeError):
    """A problem the user can fix (bad dataset, existing output, wrong shape, corrupt file...).

    The message names the file/field/key and what was expected.
    """


class ArgsError(UserError, ValueError):
    """A bad command-line option or config value: unknown key, wrong type, value out of range."""

"""Errors a user can cause and fix; CLIs print them as one line and exit with status 2."""


class UserError(RuntimeError):
    """A problem the user can fix (bad dataset, existing output, wrong shape, corrupt file...).

    The message names the file/field/key and what was expected.
    """


class ArgsError(UserError, ValueError):
    """A bad command-line option or config value: unknown key, wrong type, value out of range."""


def _mb(n: float) -> str:
    return f"{n / 1e6:.1f} MB" if n >= 1e5 else f"{max(n / 1e3, 0.1):.1f} kB"


def os_error(err: OSError, path, needed_bytes: int | None = None) -> UserError:
    """One line for an OSError while writing `path`: which path, and for a full disk the free space
    there and about how much the write needed. The rerun of the same command resumes from what was saved."""
    import errno
    import shutil
    from pathlib import Path

    where = Path(path) if path else Path(err.filename or "?")
    if err.errno in (errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)):
        probe = where
        while not probe.exists() and probe != probe.parent:
            probe = probe.parent
        try:
            free = _mb(shutil.disk_usage(probe).free)
        except OSError:
            free = "unknown"
        need = f", about {_mb(needed_bytes)} more needed" if needed_bytes else ""
        return UserError(f"no space left on the device writing {where} ({free} free there{need}); free some space "
                         "and rerun the same command: it resumes from what was saved")
    return UserError(f"cannot write {where}: {err.strerror or err} (errno {err.errno}); fix that and rerun the "
                     "same command: it resumes from what was saved")

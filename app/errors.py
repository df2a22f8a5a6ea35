"""The errors a user can cause or meet, and the exit codes they map to.

Exit codes (documented in README.md and `texlab --help`):
  0  success
  1  internal error: a bug in texlab (the traceback is printed)
  2  bad input or usage: one line naming the file or option and the reason
  3  no OpenGL context could be created: one line naming the packages that provide one
"""

import os
import sys

EXIT_OK = 0
EXIT_BUG = 1
EXIT_USAGE = 2
EXIT_NO_GL = 3


class TexlabError(Exception):
    """An error with a one-line message meant for the user, and an exit code."""

    exit_code = EXIT_USAGE


class UsageError(TexlabError):
    """Bad input: an unknown option or value, a broken image, an unwritable output."""

    exit_code = EXIT_USAGE


class OutputExists(UsageError):
    """An output that is there already, and no --force: nothing a user has is replaced."""

    def __init__(self, path, hint: str = ""):
        super().__init__(f"{path}: already exists (use --force to overwrite{hint})")


class NoFolder(UsageError):
    """An output whose folder is not there (texlab makes only the folders it is given)."""

    def __init__(self, path):
        super().__init__(f"{path}: cannot write, folder {os.path.dirname(path) or '.'} does "
                         "not exist")


class ShaderError(TexlabError):
    """A GLSL file failed to compile or link; the message is `shaders/file.glsl:LINE: text`."""

    exit_code = EXIT_USAGE


class NoContextError(TexlabError):
    """No OpenGL context could be created with any backend asked for."""

    exit_code = EXIT_NO_GL


def warn(message: str) -> None:
    """A conversion the user should know about (the work goes on): one line on stderr."""
    print(f"texlab: warning: {message}", file=sys.stderr)

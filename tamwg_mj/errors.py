"""User-facing errors: one line that names the problem and the fix, exit code 2."""

from __future__ import annotations


class UserError(Exception):
    """A problem the user can fix (bad config, missing asset, no EGL, ...).

    The CLI prints ``tamwg: error: <message>`` and exits with code 2, without a traceback.
    """


class ConfigError(UserError):
    """A configuration value is malformed, unknown or out of range."""

    def __init__(self, key: str, problem: str) -> None:
        self.key = key
        self.problem = problem
        super().__init__(f"config key '{key}': {problem}" if key else problem)


def require(condition: bool, key: str, problem: str) -> None:
    """Raise ConfigError(key, problem) unless ``condition`` holds (for ``__post_init__``)."""
    if not condition:
        raise ConfigError(key, problem)

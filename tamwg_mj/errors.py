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


def check_ranges(obj: object, ranges: dict[str, tuple[float, float, str]]) -> None:
    """Each named field of ``obj`` within its closed range ``(low, high, unit)``: the sane
    physical ranges that keep the simulation stable and the memory bounded."""
    for name, (low, high, unit) in ranges.items():
        v = getattr(obj, name)
        u = f" {unit}" if unit else ""
        require(low <= v <= high, name, f"must be in [{low:g}, {high:g}]{u}, got {v}")


MAX_LABEL = 64


def check_label(value: str, key: str) -> None:
    """A name shown in outputs (a phase, a post): non-empty, at most MAX_LABEL characters,
    no leading or trailing blanks (control characters are refused by the loader)."""
    require(bool(value) and value == value.strip(), key,
            f"must be a non-empty name without leading or trailing spaces, got {value!r}")
    require(len(value) <= MAX_LABEL, key,
            f"is {len(value)} characters long; a name has at most {MAX_LABEL}")
    require(value.isprintable(), key, f"must be printable characters only, got {value!r}")


class TrialStopped(Exception):
    """A trial cannot go on (a wall-clock or physics-step limit, an unstable simulation):
    the runner ends it with ``outcome`` and goes on with the next trial."""

    def __init__(self, outcome: str, detail: str) -> None:
        self.outcome = outcome
        self.detail = detail
        super().__init__(f"{outcome}: {detail}")

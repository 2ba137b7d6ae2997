"""Argument types shared by the commands: each refuses a bad value with a message that says
what a good one is (argparse turns the ArgumentTypeError into the one-line error)."""

from __future__ import annotations

import argparse
import ipaddress

from tamwg_mj.config.run import MAX_SEED


def _int(text: str) -> int:
    try:
        return int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a whole number") from None


def seed(text: str) -> int:
    """A seed: a whole number in [0, 2^63 - 1]."""
    value = _int(text)
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"{value} is not a seed: give a whole number in "
                                         f"[0, {MAX_SEED}]")
    return value


def count(low: int, high: int):
    """A whole number in [low, high] (a count of poses, steps, jobs ...)."""
    def parse(text: str) -> int:
        value = _int(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{value} is out of range: give a whole number "
                                             f"in [{low}, {high}]")
        return value
    parse.__name__ = "count"
    return parse


def port_number(text: str) -> int:
    """A TCP port: 1-65535."""
    return count(1, 65535)(text)


def bind_address(text: str) -> str:
    """An IP address to listen on."""
    try:
        ipaddress.ip_address(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not an IP address: give e.g. "
                                         "127.0.0.1 (this machine) or 0.0.0.0 (all)") from None
    return text


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the usage is one --help away)."""

    def error(self, message: str):  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")

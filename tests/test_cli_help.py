"""Every command's --help: a default is shown once, and only where there is one."""

import argparse

import pytest

from clvo.cli.helpformat import HelpFormatter, no_default
from clvo.cli.main import COMMANDS, build_parser


def subparser(command: str) -> argparse.ArgumentParser:
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sub.choices[command]


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_help_shows_each_default_once_and_never_none(command):
    p = subparser(command)
    assert p.formatter_class is HelpFormatter
    fmt = HelpFormatter(command)
    for action in p._actions:
        shown = fmt._get_help_string(action) or ""
        if "default" in (action.help or "") or action.required or no_default(action):
            assert shown == (action.help or ""), (action.option_strings, shown)
    text = " ".join(p.format_help().split())
    assert "(default: None)" not in text and "(default: False)" not in text


def test_a_plain_default_is_still_shown_zero_included():
    assert "(default: kitti)" in " ".join(subparser("metrics").format_help().split())
    assert "(default: 0)" in " ".join(subparser("synth").format_help().split())  # --seed 0: 0 == False, but it is a default

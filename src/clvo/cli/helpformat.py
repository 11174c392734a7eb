"""The help layout every ``clvo`` command shares."""

import argparse


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's defaults in the help, but only where they say something: not for a required
    option, a flag, an option without a default, or one whose help already names its default."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or action.required or no_default(action) or action.nargs == 0:
            return text
        return super()._get_help_string(action)


def no_default(action) -> bool:
    """None, False or SUPPRESS by identity: a default of 0 or 0.0 equals False, and is a default."""
    return action.default is None or action.default is False or action.default is argparse.SUPPRESS

"""``clvo`` entry point. Sub-commands import what they need only when run, so ``clvo metrics``
never imports torch and starts in well under a second."""

import argparse
import sys

from . import adapt, baseline, compare, convert, export, flow_eval, infer, metrics, pretrain_flow, reproduce, synth, train
from . import eval as eval_cmd

COMMANDS = {"metrics": metrics, "synth": synth, "train": train, "eval": eval_cmd, "infer": infer, "baseline": baseline, "pretrain-flow": pretrain_flow,
            "flow-eval": flow_eval, "reproduce": reproduce, "convert": convert,
            "adapt": adapt, "export": export, "compare": compare}


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = argparse.ArgumentParser(prog="clvo", description="CL-VO: learned monocular visual odometry and its evaluation.")
    parser.add_argument("--version", action="version", version=f"clvo {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for module in COMMANDS.values():
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from ..io import FormatError

    args = build_parser().parse_args(argv)
    try:
        return COMMANDS[args.command].run(args) or 0
    except FormatError as exc:
        print(f"clvo {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, FileExistsError, FileNotFoundError, ImportError) as exc:
        print(f"clvo {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # permissions, a full disk, a folder where a file should be: the path and the reason
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"clvo {args.command}: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:
        import yaml  # here, not at start-up: every command parses its YAML after argparse

        if not isinstance(exc, yaml.YAMLError):
            raise
        print(f"clvo {args.command}: error: {yaml_message(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"clvo {args.command}: interrupted; a training run resumes with --resume, clvo reproduce skips what finished", file=sys.stderr)
        return 130


def yaml_message(exc) -> str:
    """A YAML syntax error (of a config, a plan or a key=value override) as one line: the file, the
    line and column (1-based) and what the parser expected."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    if mark is None:
        return f"YAML: {problem}"
    name = mark.name if mark.name and not mark.name.startswith("<") else "the YAML text"
    return f"{name}, line {mark.line + 1}, column {mark.column + 1}: {problem} (a YAML syntax error)"


if __name__ == "__main__":
    sys.exit(main())

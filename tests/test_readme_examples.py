"""README's "Evaluate any trajectory" examples, run as a user would type them (in a clone with
``../shared`` beside it), print what README says they print: the metrics table to the last digit
(kitti-odom-eval's published numbers for this estimate are checked in test_kitti_odom_eval) and the
comparison's mean."""

import contextlib
import io
import re
import shlex
from pathlib import Path

from clvo.cli.main import main

from .conftest import shared

README = Path(__file__).resolve().parents[1] / "README.md"


def section(title: str) -> str:
    text = README.read_text()
    start = text.index(f"## {title}\n")
    return text[start : text.index("\n## ", start + 1)]


def examples(text: str) -> list[tuple[list[list[str]], str, list[str]]]:
    """Each ``sh`` block's commands (continuations joined, ``.venv/bin/clvo`` dropped), the word
    that introduces the block after it (``prints`` or ``ends with``) and that block's lines."""
    found = []
    for m in re.finditer(r"```sh\n(.*?)```\n\n(prints|ends with)\n\n```\n(.*?)```", text, re.S):
        commands = [shlex.split(c)[1:] for c in m.group(1).replace("\\\n", " ").splitlines() if c.strip()]
        found.append((commands, m.group(2), m.group(3).rstrip("\n").splitlines()))
    return found


def test_the_evaluation_examples_print_what_readme_says(tmp_path, monkeypatch):
    data = shared("results", "kitti_odom_eval_example_1")
    clone = tmp_path / "clone"
    clone.mkdir()
    (tmp_path / "shared").symlink_to(data.parents[2], target_is_directory=True)  # ../shared beside the clone
    monkeypatch.chdir(clone)
    blocks = examples(section("Evaluate any trajectory"))
    assert [how for _, how, _ in blocks] == ["prints", "ends with"]
    for commands, how, expected in blocks:
        for argv in commands:
            printed = io.StringIO()
            with contextlib.redirect_stdout(printed):
                assert main(argv) == 0, argv
        lines = [line.rstrip() for line in printed.getvalue().rstrip("\n").splitlines()]
        assert (lines if how == "prints" else lines[-len(expected) :]) == [line.rstrip() for line in expected]
    assert (clone / "runs" / "compare-example" / "compare_09.png").is_file() and (clone / "runs" / "metrics-example" / "result.zip").is_file()

"""The README keeps its promises: two set-up commands that exist, and the numbers it prints."""

import re
import subprocess

from conftest import ROOT


def first_code_block(text: str) -> list[str]:
    block = re.search(r"```[a-z]*\n(.*?)```", text, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_first_block_is_two_make_targets_that_exist():
    """Exactly two commands, each a target make knows (checked with a dry run)."""
    commands = first_code_block((ROOT / "README.md").read_text())
    assert commands == ["make paper", "make test"]
    for command in commands:
        target = command.split()[1]
        dry = subprocess.run(["make", "-n", target], cwd=ROOT, capture_output=True, text=True)
        assert dry.returncode == 0, dry.stderr


def test_ci_runs_the_readme_test_command():
    assert "make test" in (ROOT / ".ci" / "run").read_text()


def test_printed_payload_matches_a_solve(solved):
    """The example's payload line is what the solver returns today."""
    import json

    payload = json.loads((solved / "result.json").read_text())["payload_kg"]
    assert f"payload {payload:.4f} kg" in (ROOT / "README.md").read_text()

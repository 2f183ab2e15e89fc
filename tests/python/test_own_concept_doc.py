"""docs/own_concept.md is executed: its shell commands (and Python snippets) run, in order, from a scratch directory
that sees the repository's docs/, and must succeed; every TOML excerpt it shows is part of
the concept file it builds (docs/own_concept/pad_gripper.toml), and every output excerpt it
shows is printed by the command before it. So the tutorial cannot drift from the code."""
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "own_concept.md"
CONCEPT = REPO / "docs" / "own_concept" / "pad_gripper.toml"

FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def blocks():
    """(language, text) of every fenced block, in document order."""
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(DOC.read_text())]


def commands(text):
    """The commands of a bash block: comments and blank lines dropped, '\\' continuations joined."""
    out, pending = [], ""
    for line in text.splitlines():
        if not pending and (not line.strip() or line.lstrip().startswith("#")):
            continue
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        out.append(pending + line)
        pending = ""
    assert not pending, "a bash block ends in a continuation"
    return out


def test_the_tutorial_has_commands_excerpts_and_outputs():
    kinds = [k for k, _ in blocks()]
    assert kinds.count("bash") >= 4 and kinds.count("toml") >= 5 and kinds.count("text") >= 2


def test_every_toml_excerpt_is_in_the_concept_file():
    concept = CONCEPT.read_text()
    for kind, text in blocks():
        if kind == "toml":
            assert text in concept, f"this excerpt of the tutorial is not in {CONCEPT.name}:\n{text}"


@pytest.mark.slow
def test_the_documented_steps_run(tmp_path):
    (tmp_path / "docs").symlink_to(REPO / "docs")
    last_stdout = None
    ran = 0
    for kind, text in blocks():
        if kind == "bash":
            for cmd in commands(text):
                argv = shlex.split(cmd)
                assert argv[0] in ("orthograsp", "mkdir"), f"the tutorial runs orthograsp (and mkdir), not {argv[0]}"
                if argv[0] == "orthograsp":
                    argv = [sys.executable, "-m", "orthograsp", *argv[1:]]
                proc = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=1200)
                assert proc.returncode == 0, f"{cmd}\nexit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
                last_stdout = proc.stdout
                ran += 1
        elif kind == "python":
            proc = subprocess.run([sys.executable, "-c", text], cwd=tmp_path, capture_output=True, text=True,
                                  timeout=1200)
            assert proc.returncode == 0, f"{text}\n{proc.stderr}"
            last_stdout = proc.stdout
            ran += 1
        elif kind == "text":
            assert last_stdout is not None, "an output excerpt before any command"
            for line in text.splitlines():
                if line.strip() and line.strip() != "...":
                    assert line in last_stdout, f"the tutorial shows a line the command did not print:\n{line}\n" \
                                                f"it printed:\n{last_stdout}"
    assert ran >= 5
    assert (tmp_path / "results" / "pad_sweep" / "results.parquet").exists()
    assert (tmp_path / "results" / "pad_vs_exemplary" / "COMPARE.md").exists()

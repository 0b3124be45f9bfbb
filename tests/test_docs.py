"""The documentation runs as written, and points at nothing outside the repository.

A code block in README.md or docs/*.md runs in this test when the line before its opening fence
is `<!-- runnable -->`. Python blocks run in a fresh interpreter, bash blocks under
`bash -euo pipefail`, both from the repository root, with `.venv/bin/` standing for this
interpreter's bin folder. Only quick blocks are marked (each a few seconds, the SB3 one ~10 s).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
MARK = "<!-- runnable -->"
FENCE = re.compile(r"^```(\w*)\s*$")


def runnable_blocks():
    out = []
    for path in DOCS:
        lines = path.read_text().splitlines()
        for i, line in enumerate(lines):
            if line.strip() != MARK:
                continue
            m = FENCE.match(lines[i + 1]) if i + 1 < len(lines) else None
            assert m and m.group(1) in ("python", "bash"), \
                f"{path.name}:{i + 1}: {MARK} must stand right before a ```python or ```bash block"
            end = next(j for j in range(i + 2, len(lines)) if lines[j].startswith("```"))
            out.append(pytest.param(m.group(1), "\n".join(lines[i + 2:end]),
                                    id=f"{path.relative_to(ROOT)}:{i + 2}"))
    return out


BLOCKS = runnable_blocks()


def test_some_blocks_are_marked():
    ids = " ".join(p.id for p in BLOCKS)
    assert "README.md" in ids and "docs/" in ids


@pytest.mark.parametrize("lang,code", BLOCKS)
def test_block_runs(lang, code):
    bindir = str(Path(sys.executable).parent)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg",
           "PATH": bindir + os.pathsep + os.environ.get("PATH", "")}
    code = code.replace(".venv/bin/", bindir + "/")
    cmd = [sys.executable, "-c", code] if lang == "python" else \
        ["bash", "-euo", "pipefail", "-c", code]
    p = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{code}\n--- stdout\n{p.stdout[-2000:]}\n--- stderr\n{p.stderr[-3000:]}"


def test_nothing_points_outside_the_repository():
    """A clone has nothing beside it: no file may refer to the folder the project came from."""
    needle = "../" + "shared"
    skip = {".git", ".venv", "runs", "__pycache__", ".pytest_cache", ".hypothesis", "build"}
    bad = []
    for p in ROOT.rglob("*"):
        parts = p.relative_to(ROOT).parts
        if not p.is_file() or skip & set(parts) or any(q.endswith(".egg-info") for q in parts) or \
                p.suffix not in (".py", ".md", ".toml", ".yml", ".yaml", ".sh", ".cff", ".txt", ""):
            continue
        try:
            if needle in p.read_text():
                bad.append(str(p.relative_to(ROOT)))
        except UnicodeDecodeError:
            continue
    assert not bad, bad


def test_readme_starts_with_the_two_commands_ci_runs():
    """README.md's first block: the main job and the tests, each after its own set-up; the
    second is what .ci/run runs (its set-up, then its test command)."""
    text = (ROOT / "README.md").read_text()
    block = text.split("```bash\n", 1)[1].split("```", 1)[0].strip().splitlines()
    assert block == ["bash scripts/bootstrap.sh && .venv/bin/python train.py",
                     "bash scripts/bootstrap.sh --test && .venv/bin/python -m pytest -q"]
    ci = [line for line in (ROOT / ".ci" / "run").read_text().splitlines()
          if line and not line.startswith(("#", "set ", "cd "))]
    setup, tests = block[1].split(" && ")
    assert ci[0] == setup and ci[-1] == tests, ci

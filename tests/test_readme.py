"""The README as a new user reads it: every `pawjump` line of its bash blocks runs (exit 0, no traceback;
`view` needs a display and is skipped) in a fresh folder, in order (the analyses read the store that the
`optimize` line writes), and where a line shows a jump, the jump takes off (an obstacle shown is cleared);
its first python snippet prints a jump height above 0. The blocks are parsed from README.md, not copied.

One test, the lines two at a time (a store's lines in order), about 3 minutes on an idle 2-core machine
with warm numba caches: it is marked ``readme`` (run it alone with ``pytest -m readme``, leave it out with
``-m "not readme"``) and has a timeout.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BIN = Path(sys.executable).parent


def blocks(text: str) -> list[tuple[str, str]]:
    """(language, body) of every ```bash / ```python block."""
    return re.findall(r"```(bash|python)\n(.*?)```", text, re.S)


def pawjump_lines(text: str) -> list[str]:
    """Every `pawjump` command of the bash blocks, in order, comments dropped, `;` split, `.venv/bin/`
    dropped, `view` left out."""
    out = []
    for lang, body in blocks(text):
        if lang != "bash":
            continue
        for line in body.splitlines():
            cmd = line.split("#")[0].strip()
            for part in (c.strip() for c in cmd.split(";")):
                part = re.sub(r"^\.venv/bin/pawjump\b", "pawjump", part)
                if re.match(r"pawjump\b", part) and not re.match(r"pawjump view\b", part):
                    out.append(part)
    return out


def _env() -> dict[str, str]:
    return {**os.environ, "MPLBACKEND": "Agg", "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}


def _json(stdout: str) -> dict | None:
    """The JSON object on stdout (one line, or indented over several)."""
    for text in (stdout, (stdout.strip().splitlines() or [""])[0]):
        try:
            payload = json.loads(text)
        except json.JSONDecodeError:
            continue
        return payload if isinstance(payload, dict) else None
    return None


def check_outcome(cmd: str, stdout: str) -> str | None:
    """What is wrong with a line's result where it shows a jump (None: nothing): a `simulate --json`
    takes off (and clears any obstacle it names); a `sensitivity --json` base jump and a `robustness --json`
    mean height are above 0."""
    args = shlex.split(cmd)
    if "--json" not in args:
        return None
    payload = _json(stdout)
    if args[1] == "simulate":
        if payload is None:
            return "no JSON object on stdout"
        if payload.get("takeoff_time_s") is None:
            return f"no takeoff ({payload.get('zero_height_reason') or payload.get('failure_reason')})"
        if "--obstacle-height" in args and payload.get("obstacle_cleared") is False:
            return "the obstacle is not cleared"
    if args[1] == "sensitivity" and not (payload and payload["base_jump_height_m"] > 0.0):
        return "the base jump does not take off"
    if args[1] == "robustness" and not (payload and (payload["jump_height_m"]["mean"] or 0.0) > 0.0):
        return "no perturbed jump takes off"
    return None


def test_readme_is_parsed():
    lines = pawjump_lines(README.read_text(encoding="utf-8"))
    assert len(lines) >= 20 and any(c.startswith("pawjump simulate") for c in lines)
    assert [lang for lang, _ in blocks(README.read_text(encoding="utf-8"))].count("python") >= 1


def tasks(lines: list[str]) -> list[list[str]]:
    """The lines as tasks that may run side by side: the lines naming one store (``sqlite:///FILE``) run
    in their README order as one task (the analyses read what the `optimize` line wrote), every other
    line is a task of its own."""
    chains: dict[str, list[str]] = {}
    out: list[list[str]] = []
    for cmd in lines:
        store = re.search(r"sqlite:///(\S+)", cmd)
        if store is None:
            out.append([cmd])
        elif store.group(1) in chains:
            chains[store.group(1)].append(cmd)
        else:
            chains[store.group(1)] = [cmd]
            out.append(chains[store.group(1)])
    return sorted(out, key=len, reverse=True)   # the long chain first


def run_line(cmd: str, cwd: Path) -> str | None:
    """What went wrong running ``cmd`` (None: it ran and what it shows holds)."""
    try:
        p = subprocess.run(cmd, shell=True, cwd=cwd, env=_env(), capture_output=True, text=True, timeout=300)
    except subprocess.TimeoutExpired:
        return f"`{cmd}`: still running after 300 s"
    if p.returncode != 0 or "Traceback" in p.stdout + p.stderr:
        return f"`{cmd}`: exit {p.returncode}: {(p.stderr.strip().splitlines() or [''])[-1][:200]}"
    wrong = check_outcome(cmd, p.stdout)
    return f"`{cmd}`: {wrong}" if wrong else None


def test_tasks_keep_a_store_s_lines_in_order():
    lines = ["pawjump a", "pawjump optimize --storage sqlite:///runs.db", "pawjump b",
             "pawjump analyze rsm --storage sqlite:///runs.db", "pawjump export-trials --storage sqlite:///runs.db"]
    assert tasks(lines) == [[lines[1], lines[3], lines[4]], ["pawjump a"], ["pawjump b"]]


@pytest.mark.readme
@pytest.mark.timeout(420)
def test_every_readme_line_runs_and_every_jump_shown_takes_off(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    text = README.read_text(encoding="utf-8")
    snippet = next(body for lang, body in blocks(text) if lang == "python")

    def run_task(task: list[str]) -> list[str]:
        return [w for w in (run_line(cmd, tmp_path) for cmd in task) if w]

    def run_snippet() -> list[str]:
        p = subprocess.run([sys.executable, "-c", snippet], cwd=tmp_path, env=_env(), capture_output=True,
                           text=True, timeout=300)
        first = (p.stdout.split() or ["none"])[0]
        if p.returncode != 0 or not re.fullmatch(r"[0-9.e+-]+", first) or not float(first) > 0.0:
            return [f"python snippet: exit {p.returncode}, printed {p.stdout.strip()[:60]!r} {p.stderr[-200:]}"]
        return []

    # two at a time: the commands are single processes, most of them on one core
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = [pool.submit(run_task, t) for t in tasks(pawjump_lines(text))] + [pool.submit(run_snippet)]
        bad = [w for f in futures for w in f.result()]
    assert not bad, "\n".join(bad)

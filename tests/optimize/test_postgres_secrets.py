"""Issue 23 item 1: a run on a PostgreSQL URL with a password prints and writes that password nowhere
(the server trusts every connection, so any password opens it: the URL carries one all the same)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pawjump.cli import app

PASSWORD = "s3cretpw-issue23"


def _with_password(url: str) -> str:
    head, _, rest = url.partition("://")
    user, _, host = rest.partition("@")
    return f"{head}://{user}:{PASSWORD}@{host}"


def test_a_whole_run_on_a_password_url_never_shows_the_password(postgres_url, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    url = _with_password(postgres_url)
    runner = CliRunner()
    outputs = []
    base = ["--function", "synthetic", "--population", "6", "--workers", "0", "--storage", url, "--study", "s"]
    runs = [
        ["optimize", *base, "--generations", "2", "--json", "--plot", "plots"],
        ["optimize", *base, "--generations", "3", "--resume"],                      # the table and its footer
        ["optimize", *base, "--generations", "3"],                                  # "already exists"
        ["optimize", *base[:-2], "--study", "nosuch", "--generations", "3", "--resume"],   # "no study named"
        ["export-trials", "--storage", url, "--study", "s", "--out", "t.csv"],
        ["export-trials", "--storage", url, "--study", "nosuch", "--out", "u.csv"],
        ["analyze", "rsm", "--storage", url, "--study", "s", "--json"],
        ["analyze", "rsm", "--storage", url, "--study", "nosuch"],
        ["report", "--storage", url, "--study", "s", "--out", "rep", "--no-best-jump", "--sobol-n", "64"],
    ]
    for args in runs:
        result = runner.invoke(app, args)
        outputs.append((args[0], result.exit_code, result.stdout + result.stderr))
        assert "Traceback" not in result.stdout + result.stderr, (args, result.stderr)
    summary = json.loads(outputs[0][2][outputs[0][2].index("{"):outputs[0][2].rindex("}") + 1])
    assert summary["storage"].endswith("@" + postgres_url.partition("@")[2]) and ":***@" in summary["storage"]
    assert outputs[1][1] == 0 and ":***@" in outputs[1][2]
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert any(p.name == "t.csv" for p in written) and any(p.name == "convergence.csv" for p in written)
    for command, _, text in outputs:
        assert PASSWORD not in text, command
    for path in written:
        assert PASSWORD.encode() not in Path(path).read_bytes(), path

import pytest

from pawjump.optimize import default_space
from pawjump.optimize.synthetic import Bowl


@pytest.fixture
def space():
    return default_space()


@pytest.fixture
def bowl(space):
    return Bowl.in_space(space)


@pytest.fixture
def storage_url(tmp_path):
    return f"sqlite:///{tmp_path / 'store.db'}"


@pytest.fixture(scope="session")
def postgres_server():
    """A real PostgreSQL server on 127.0.0.1 for this session (scripts/postgres.sh), or a skip with the
    reason when it cannot start (no PostgreSQL binaries, no psycopg)."""
    import socket
    import subprocess
    from pathlib import Path

    pytest.importorskip("psycopg", reason="psycopg is not installed (pip install -e '.[test]')")
    script = Path(__file__).resolve().parents[2] / "scripts" / "postgres.sh"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    started = subprocess.run(["bash", str(script), "start", str(port)], capture_output=True, text=True, timeout=120)
    if started.returncode != 0:
        reason = (started.stderr.strip().splitlines() or ["unknown error"])[-1]
        print(f"\nPostgreSQL tests skipped: the server could not start: {reason}")
        pytest.skip(f"PostgreSQL server could not start: {reason}")
    values = dict(line.split("=", 1) for line in started.stdout.splitlines() if "=" in line)
    try:
        yield values["URL"]
    finally:
        subprocess.run(["bash", str(script), "stop", values["PGDIR"]], capture_output=True, timeout=60)


@pytest.fixture
def postgres_url(postgres_server, request):
    """A fresh database on the session's server for one test."""
    import re

    import psycopg

    name = "t_" + re.sub(r"[^a-z0-9]+", "_", request.node.name.lower())[:50]
    admin = postgres_server.replace("postgresql+psycopg://", "postgresql://")
    with psycopg.connect(admin, autocommit=True) as conn:
        conn.execute(f'DROP DATABASE IF EXISTS "{name}"')
        conn.execute(f'CREATE DATABASE "{name}"')
    return postgres_server.rsplit("/", 1)[0] + "/" + name

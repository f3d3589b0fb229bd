"""Traces carry their provenance (issue 22 item 7): Parquet schema metadata, a CSV header comment line."""

import datetime as dt

import pandas as pd
import pyarrow.parquet as pq
import pytest

from pawjump import __version__
from pawjump.robot.spec import load_robot
from pawjump.study.provenance import git_commit, robot_sha256, trace_provenance
from pawjump.study.tables import CSV_PROVENANCE_PREFIX, PROVENANCE_KEY, read_provenance, read_table, write_table

PAW = load_robot(None)
FRAME = pd.DataFrame({"time_s": [0.0, 0.0005], "cg_z_m": [0.25, 0.2501]})
WHEN = dt.datetime(2026, 1, 2, 3, 4, 5, tzinfo=dt.timezone.utc)


def _provenance():
    return trace_provenance(PAW, preset="physical-wide", params={"omega2": 97.84}, engine="mujoco",
                            timestep_s=5e-4, now=WHEN)


def test_trace_provenance_names_version_robot_preset_params_engine_and_commit():
    p = _provenance()
    assert p == {"pawjump_version": __version__, "created_utc": "2026-01-02T03:04:05+00:00", "robot_name": "PAW",
                 "robot_sha256": robot_sha256(PAW), "preset": "physical-wide", "params": {"omega2": 97.84},
                 "engine": "mujoco", "timestep_s": 5e-4, "git_sha": git_commit()}
    assert p["git_sha"] is None or len(p["git_sha"]) == 40   # a checkout's commit, or none in an installed wheel


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_table_keeps_its_provenance_and_reads_back_unchanged(tmp_path, suffix):
    path = write_table(FRAME, tmp_path / f"trace{suffix}", provenance=_provenance())
    assert read_provenance(path) == _provenance()
    pd.testing.assert_frame_equal(read_table(path), FRAME)


def test_the_parquet_provenance_is_schema_metadata(tmp_path):
    path = write_table(FRAME, tmp_path / "trace.parquet", provenance=_provenance())
    metadata = pq.read_schema(path).metadata
    assert PROVENANCE_KEY.encode() in metadata and b"physical-wide" in metadata[PROVENANCE_KEY.encode()]


def test_the_csv_provenance_is_one_header_comment_line(tmp_path):
    path = write_table(FRAME, tmp_path / "trace.csv", provenance=_provenance())
    first, header = path.read_text().splitlines()[:2]
    assert first.startswith(CSV_PROVENANCE_PREFIX) and '"robot_name": "PAW"' in first
    assert header == "time_s,cg_z_m"


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_a_table_without_provenance_has_none(tmp_path, suffix):
    path = write_table(FRAME, tmp_path / f"plain{suffix}")
    assert read_provenance(path) is None
    pd.testing.assert_frame_equal(read_table(path), FRAME)

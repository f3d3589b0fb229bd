"""Sweep grids (Table 4.7), runs, trends on synthetic data with known slopes, figures."""

import numpy as np
import pandas as pd
import pytest

from pawjump.simple import SimpleModelError, TABLE_4_2
from pawjump.simple.figures import FIGURES, LINE_STYLE_NAMES, figure_of, write_figures
from pawjump.simple.sweep import (
    BASE_COMPRESSION_M,
    TABLE_4_7,
    add_pi_groups,
    build_grid,
    parse_vary,
    run_point,
    run_sweep,
    write_runs,
)
from pawjump.simple.trends import trends_markdown, trends_table


def test_table_4_7_axes_and_full_grid_size():
    assert TABLE_4_7["d_e"].values == (0.112, 0.162, 0.212, 0.262, 0.312)
    assert TABLE_4_7["d0"].values == (0.023, 0.018, 0.013, 0.008, 0.003)
    assert TABLE_4_7["l"].values == (0.222, 0.272, 0.322, 0.372, 0.422)
    assert TABLE_4_7["m"].values == (10.7, 15.7, 20.7)
    assert TABLE_4_7["I"].values == (0.0372, 0.372, 3.72)
    assert TABLE_4_7["k"].values == (4400.0, 6400.0, 8400.0, 10400.0, 12400.0)
    assert BASE_COMPRESSION_M == pytest.approx(0.013)
    grid = build_grid()
    assert len(grid) == 5625
    assert len({tuple(sorted(p.items())) for p in grid}) == 5625
    assert all(p["d_e"] - p["d0"] > 0.08 for p in grid)  # every d0 = d_e - c is a valid leg length


def test_oat_grid_and_subsets():
    oat = build_grid(grid="oat")
    assert len(oat) == 1 + 4 + 4 + 4 + 2 + 2 + 4
    assert oat[0] == {name: axis.base for name, axis in TABLE_4_7.items()}
    assert len(build_grid(("d0", "l"), "full")) == 25
    assert len(build_grid(("k",), "oat")) == 5


def test_varying_d_e_alone_keeps_the_compression():
    for point in build_grid(("d_e",), "full"):
        record = run_point(point)
        assert record["d_e"] - record["d0"] == pytest.approx(0.013)


@pytest.mark.parametrize("text,message", [("", "at least one"), ("d_e,x", "unknown variable 'x'"), ("l,l", "repeated")])
def test_bad_vary(text, message):
    with pytest.raises(SimpleModelError, match=message):
        parse_vary(text)


def test_bad_grid_kind_and_workers():
    with pytest.raises(SimpleModelError, match="grid: must be one of full, oat"):
        build_grid(grid="random")
    with pytest.raises(SimpleModelError, match="workers: must be >= 1"):
        run_sweep(build_grid(("k",), "oat"), workers=0)


def test_run_sweep_records_every_run_and_parallel_matches_serial():
    points = build_grid(("d0", "k", "m"), "full")[:60]
    serial = run_sweep(points, workers=1)
    parallel = run_sweep(points, workers=2, chunk_size=20)
    assert len(serial) == 60
    pd.testing.assert_frame_equal(serial, parallel)
    for column in ("l", "m", "k", "I", "d_e", "d0", "takeoff_event", "took_off", "upward", "takeoff_velocity_m_s",
                   "takeoff_angle_rad", "pi_v", "pi_d0", "pi_de", "pi_k", "pi_I", "pi_g", "time_scale_s"):
        assert column in serial
    took = serial[serial["took_off"]]
    assert (took["upward"] == (took["takeoff_angle_rad"] > 0)).all()
    assert (took["energy_balance_relative"] < 1e-4).all()


def test_write_runs(tmp_path):
    runs = run_sweep(build_grid(("k",), "oat"), workers=1)
    write_runs(runs, tmp_path / "runs.csv")
    back = pd.read_csv(tmp_path / "runs.csv")
    assert len(back) == 5 and back["pi_v"].notna().all()
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        with pytest.raises(SimpleModelError, match="Parquet needs pyarrow"):
            write_runs(runs, tmp_path / "runs.parquet")


def synthetic_runs():
    """All six variables on the full grid subset (d0, l, k, m); pi_v a known linear function."""
    rows = []
    for p in build_grid(("d0", "l", "k", "m"), "full"):
        rows.append({"l": p["l"], "m": p["m"], "k": p["k"], "I": p["I"], "d_e": p["d_e"],
                     "compression_m": p["d0"], "d0": p["d_e"] - p["d0"], "took_off": True})
    runs = add_pi_groups(pd.DataFrame(rows))
    # pi_v = 10 - 4 pi_d0 + 0.001 pi_k; upward where k > 8400
    runs["pi_v"] = 10.0 - 4.0 * runs["pi_d0"] + 0.001 * runs["pi_k"]
    runs["upward"] = runs["k"] > 8400
    runs["takeoff_angle_rad"] = np.where(runs["upward"], 0.2, -0.2)
    return runs


def test_trends_recover_known_slopes():
    table = trends_table(synthetic_runs()).set_index(["group", "takeoff"])
    for category in ("upward", "descending"):
        row = table.loc[("pi_d0", category)]
        assert row["along_d0_median_slope"] == pytest.approx(-4.0)
        assert row["along_d0_positive_share"] == 0.0
        row = table.loc[("pi_k", category)]
        assert row["along_k_median_slope"] == pytest.approx(0.001)
        assert row["along_m_median_slope"] == pytest.approx(0.001)
        assert row["along_k_positive_share"] == 1.0
    assert table.loc[("pi_d0", "upward"), "runs"] == 5 * 5 * 2 * 3
    assert table.loc[("pi_d0", "descending"), "runs"] == 5 * 5 * 3 * 3
    assert table.loc[("pi_I", "upward"), "along_I_lines"] == 0  # I itself never varied
    assert table.loc[("pi_I", "upward"), "along_m_lines"] == 5 * 5 * 2
    text = trends_markdown(trends_table(synthetic_runs()))
    assert "| d0 / l | upward |" in text and "d0 varied: -4 (" in text


def test_figures_are_written_for_the_slices_present(tmp_path):
    written = write_figures(synthetic_runs(), tmp_path)
    names = {w.path.name for w in written}
    assert names == {"fig_4_3_extended_leg.png", "fig_4_4_initial_leg.png", "fig_4_5_spring.png",
                     "fig_4_6_inertia.png"}
    assert write_figures(synthetic_runs().query("l == 0.322 and m == 15.7 and k == 8400")[:1], tmp_path / "few") == []
    for w in written:
        assert w.path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert w.caption.startswith("Figure 4.") and "\n" not in w.caption
    assert {f.number for f in FIGURES} == {"4.3", "4.4", "4.5", "4.6"}
    assert TABLE_4_2.l == TABLE_4_7["l"].base


def test_figures_explain_their_line_styles_in_the_legend(check_figure_rules):
    for spec in FIGURES:
        fig = figure_of(synthetic_runs(), spec)
        check_figure_rules(fig)
        (ax,) = fig.axes
        entries = [t.get_text() for t in ax.get_legend().get_texts()]
        families = {e.split(":")[0] for e in entries if e.split(":")[0] in LINE_STYLE_NAMES.values()}
        drawn = {LINE_STYLE_NAMES[ln.get_linestyle()] for ln in ax.get_lines() if ln.get_linestyle() in LINE_STYLE_NAMES}
        assert families == drawn   # each line style drawn is named in the legend
        assert ax.get_xlabel().startswith("$\\pi_") and ax.get_ylabel().startswith("$\\pi_v")   # mathtext

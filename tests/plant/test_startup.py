"""Start-up (issue 10 item 6): every kernel is cached on disk, keyed on the kernels' sources (every
module that compiles one and what it imports), and a read-only install caches in the user's cache
directory."""

import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

from pawjump.plant import kernel

from pawjump.metrics import jump as metrics

from pawjump.plant import stoprule
from pawjump.plant.jit import kernel_sources, package_stamp

SRC = Path(__file__).resolve().parents[2] / "src"


def test_the_kernels_use_the_package_wide_cache_stamp():
    for fn in (kernel._run_chunk, kernel._control_step, stoprule.stop_update, metrics._crossings):
        locator = fn._cache._impl.locator
        assert type(locator).__name__.startswith("Pawjump"), fn
        assert locator.get_source_stamp() == package_stamp()


def test_the_stamp_follows_what_the_kernels_import_and_nothing_above():
    """Every module a kernel calls into or reads a constant from is stamped (the time loop's MuJoCo
    bindings, the laws, the log's columns, the robot spec its constants come from); an edit to the CLI,
    a run or an optimizer does not recompile the kernels."""
    names = {Path(p).relative_to(SRC / "pawjump").as_posix() for p in kernel_sources()}
    for needed in ("plant/kernel.py", "plant/libmujoco.py", "plant/stoprule.py", "plant/tyre.py",
                   "plant/drivetrain.py", "plant/flight_law.py", "plant/control.py", "plant/trace.py",
                   "plant/jit.py", "metrics/jump.py", "metrics/flight.py", "robot/spec.py", "parameters.py"):
        assert needed in names, needed
    assert not any(n.startswith(("cli/", "runs/", "optimize/", "analysis/", "study/", "viz/")) for n in names), names


def test_the_time_loop_can_be_cached():
    """_run_chunk calls MuJoCo as numba external functions, not ctypes pointers (which numba refuses to
    cache: 'Cannot cache compiled function ... dynamic globals')."""
    from pawjump.parameters import PRESETS
    from pawjump.runs.jump import Scenario, simulate

    with warnings.catch_warnings():
        warnings.simplefilter("error")   # a NumbaWarning about caching fails the test
        simulate(PRESETS["manual"], scenario=Scenario(duration_s=0.2), keep_trace=False)
    assert kernel._run_chunk._cache._cache_path


def test_a_read_only_install_caches_in_the_user_cache(tmp_path):
    """A copy of the package, read-only (os.access says so also to root, who writes through file
    modes): the kernels' cache goes to ~/.cache/pawjump/numba and the first run writes it there."""
    site = tmp_path / "site"
    shutil.copytree(SRC / "pawjump", site / "pawjump", ignore=shutil.ignore_patterns("__pycache__"))
    for root, dirs, files in os.walk(site):
        for name in dirs + files:
            os.chmod(os.path.join(root, name), 0o555)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(PYTHONPATH=str(site), HOME=str(tmp_path / "home"), XDG_CACHE_HOME="")
    code = ("import os; real = os.access; os.access = lambda p, m, **k: False if str(p).startswith("
            f"{str(site)!r}) else real(p, m, **k);"
            "import pawjump; from pawjump.runs.jump import simulate, Scenario;"
            "simulate(pawjump.PRESETS['manual'], scenario=Scenario(duration_s=0.2)); print(os.environ['NUMBA_CACHE_DIR'])")
    out = subprocess.run([sys.executable, "-W", "error::UserWarning", "-c", code], env=env, capture_output=True,
                         text=True, check=True)
    cache = Path(out.stdout.strip())
    assert cache == tmp_path / "home" / ".cache" / "pawjump" / "numba"
    assert any(cache.rglob("*.nbi"))


_COLD_SIMULATE = """
import sys
from pawjump.cli import main
sys.argv = ["pawjump", "simulate", "--preset", "manual", "--json"]
try:
    main()
except SystemExit:
    pass
watched = ("scipy.linalg", "numba.np.polynomial.polynomial_core", "numba.typed.typeddict", "pydantic")
print("LOADED", *sorted(m for m in watched if m in sys.modules), file=sys.stderr)
import numpy as np
from numba import njit

@njit
def dot(a, b):   # compiled now, after kernels were loaded without numba's target refresh
    return np.dot(a, b)

a = np.arange(6.0).reshape(2, 3); b = np.arange(3.0)
print("DOT", float(np.abs(dot(a, b) - a @ b).max()), file=sys.stderr)
"""


def test_a_cold_simulate_loads_its_kernels_without_numbas_compiler_registries(tmp_path):
    """A cached kernel loads with the runtime (NRT) initialised only: no typing and lowering registries
    (`numba.np.polynomial`, `numba.typed`), no `scipy.linalg` for numba's BLAS question, no pydantic
    (Typer 0.29's parameter coercion). A kernel compiled afterwards in the same process still gets the
    registries and BLAS (numba's compiler refreshes its target itself)."""
    subprocess.run([sys.executable, "-c", _COLD_SIMULATE], capture_output=True, cwd=tmp_path, check=True)  # warm
    out = subprocess.run([sys.executable, "-c", _COLD_SIMULATE], capture_output=True, text=True, cwd=tmp_path,
                         check=True)
    lines = {ln.split()[0]: ln.split()[1:] for ln in out.stderr.splitlines() if ln.startswith(("LOADED", "DOT"))}
    assert lines["LOADED"] == []
    assert float(lines["DOT"][0]) == 0.0


def test_numbas_blas_question_is_answered_from_the_file_system(monkeypatch):
    import numba.np.linalg as numba_linalg

    from pawjump.plant import jit

    assert numba_linalg.ensure_blas.__qualname__.startswith("_ensure_blas_from_disk")
    assert jit._cython_blas_on_disk()
    numba_linalg.ensure_blas()                       # SciPy's cython BLAS is there: no error
    monkeypatch.setattr(jit, "_cython_blas_on_disk", lambda: False)
    try:
        numba_linalg.ensure_blas()
    except ImportError as exc:
        assert "scipy" in str(exc)
    else:
        raise AssertionError("ensure_blas passed without SciPy's cython BLAS")

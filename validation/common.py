"""Helpers shared by the validation cases: find the driver, run a script, read output."""
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
DRIVER = ROOT / "build" / "bin" / "liggghts"
SCRIPTS = ROOT / "input_scripts"


def mpirun_prefix(ranks):
    """mpirun command for `ranks` processes (root and oversubscription allowed)."""
    if ranks <= 1:
        return []
    exe = shutil.which("mpirun") or shutil.which("mpiexec")
    if exe is None:
        raise RuntimeError("mpirun not found: install openmpi-bin (make setup)")
    return [exe, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)]


def run_liggghts(script, variables=None, ranks=1, workdir=None, timeout=3600, check=True):
    """Run `script` through build/bin/liggghts in `workdir` (a new temporary folder if None).

    Returns (workdir, completed process, wall seconds)."""
    if not DRIVER.exists():
        raise RuntimeError(f"{DRIVER} is missing: run `make` first")
    workdir = Path(workdir or tempfile.mkdtemp(prefix="fluids_"))
    workdir.mkdir(parents=True, exist_ok=True)
    cmd = mpirun_prefix(ranks) + [str(DRIVER), "-in", str(script), "-log", "log.liggghts"]
    for key, value in (variables or {}).items():
        cmd += ["-var", key, str(value)]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    # errors="replace": LIGGGHTS 3.8 may print a garbled "special message" after an ERROR line
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, encoding="utf-8", errors="replace",
                          timeout=timeout, env=env)
    wall = time.perf_counter() - t0
    if check and proc.returncode != 0:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-25:])
        raise RuntimeError(f"liggghts failed ({proc.returncode}) in {workdir}:\n{tail}")
    return workdir, proc, wall


def error_line(output):
    """The first LIGGGHTS 'ERROR' line of a run's output, or None."""
    for line in output.splitlines():
        if line.startswith("ERROR"):
            return line
    return None


def error_of(tmp_path, text):
    """Run an input script given as text in tmp_path; its ERROR line (asserted to exist)."""
    (tmp_path / "in.bad").write_text(text)
    _, proc, _ = run_liggghts(tmp_path / "in.bad", workdir=tmp_path, check=False)
    line = error_line(proc.stdout)
    assert line is not None, proc.stdout[-1500:]
    return line


def fit_growth(t, a, t_from, t_to=None):
    """Slope of ln|a| from t_from on, up to t_to if given (least squares): a growth rate, or
    minus a decay rate."""
    m = (t >= t_from) & (np.abs(a) > 0)
    if t_to is not None:
        m &= t <= t_to
    return float(np.polyfit(t[m], np.log(np.abs(a[m])), 1)[0])


def thermo_rows(stdout):
    """The thermo table of a LIGGGHTS run: the header's names and the rows as floats."""
    lines = stdout.splitlines()
    first = next(i for i, l in enumerate(lines) if l.split()[:2] == ["Step", "Time"])
    rows = []
    for l in lines[first + 1:]:
        try:
            rows.append([float(w) for w in l.split()])
        except ValueError:  # the table ends at the run's first message
            break
    return lines[first].split(), rows

"""make report: runs cases through run.py, keeps their JSON lines and writes one page with the
machine, the date, the commit and a plot per method."""
import json
import subprocess
import sys

import report


def test_report_runs_a_case_and_writes_the_page(tmp_path):
    out = tmp_path / "rep"
    proc = subprocess.run([sys.executable, str(report.ROOT / "validation/report.py"), "--out", str(out), "--only",
                           "lb-couette", "ladd-momentum"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    data = json.loads((out / "results.json").read_text())
    cases = {r["case"]: r for r in data["results"]}
    assert set(cases) == {"lb-couette", "ladd-momentum"}
    # the errors are the cases' own (Couette exact to round-off, momentum drift below 1e-12)
    assert cases["lb-couette"]["error"] < 1e-9 and cases["ladd-momentum"]["error"] < 1e-12
    assert all(r["wall_s"] > 0 and r["passed"] for r in cases.values())
    page = (out / "report.md").read_text()
    assert data["stamp"]["commit"] in page and data["stamp"]["machine"]["cpu"] in page
    assert "## LB fluid" in page and "## LB grains" in page
    assert (out / "error_vs_wall_lb_fluid.png").stat().st_size > 1000


def test_a_case_that_fails_to_run_is_reported_as_failed(tmp_path):
    stamp = {"commit": "abc", "date": "2026-12-20", "machine": {"cpu": "x", "cores": 2, "system": "y"}}
    rows = [{"method": "SPH-DEM", "case": "sps", "args": ["--resolution", "2"], "meaning": "", "passed": False,
             "failure": "boom"},
            {"method": "SPH-DEM", "case": "sps", "args": ["--resolution", "3"], "meaning": "m", "passed": True,
             "error": 0.004, "tolerance": 0.01, "wall_s": 12.0, "ranks": 1, "resolution": 3}]
    page = report.write_report(rows, stamp, tmp_path).read_text()
    assert "no (did not run)" in page and "| 0.004 |" in page


def test_every_listed_case_is_one_run_py_knows():
    """A case the report lists must exist in run.py (a renamed case would only show up as
    a failed row at `make report` time)."""
    usage = (report.ROOT / "validation/run.py").read_text()
    for method, case, extra, meaning in report.QUICK + report.LONG:
        assert case in usage, case
    assert any(m == "LB Shan-Chen" for m, *_ in report.QUICK)

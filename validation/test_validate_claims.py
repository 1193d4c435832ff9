"""The validation commands of `make validate` can fail: sweep_sps.py's claims against the
documented sedimentation table, and the lb_sedimentation case (quick form here; `--full` in
make validate)."""
import copy
import json
import sys
from pathlib import Path

import pytest

import lb_sedimentation

sys.path.insert(0, str(Path(__file__).resolve().parent))
import sweep_sps  # noqa: E402

ROWS = Path(__file__).resolve().parent.parent / "docs" / "validation_sps.json"


def test_sweep_claims_hold_for_the_documented_table_and_fail_when_it_moves():
    rows = json.loads(ROWS.read_text())
    assert len(rows) == 12 and sweep_sps.claims(rows) == []
    for series, hd, key, value in (("one-way, h_c = h", 2.0, "error", 0.012),
                                   ("two-way, h_c = max(h, 5d)", 1.5, "error", 0.011),
                                   ("two-way, h_c = h", 2.0, "v_end", None),
                                   ("one-way, h_c = h", 3.0, "hydrostatic_error", 0.02)):
        bad = copy.deepcopy(rows)
        r = next(r for r in bad if r["series"] == series and r["resolution"] == hd)
        r[key] = r["v_exact_end"] * 1.03 if value is None else value  # 3% fast, documented 6.6%
        assert sweep_sps.claims(bad), (series, hd, key)


@pytest.mark.validation
def test_lb_sedimentation_quick_settles_into_a_bed(tmp_path):
    # Fails as of this commit: the grains fall stably, but once they reach the floor and
    # each other the fluid in the sub-spacing gaps passes machmax (0.73 at step 2700 of the
    # quick form), with and without pair_style lbm/lubricate; the fluid's mass also drifts by
    # 0.8% through covering and uncovering. Kept out of `make test` until that is fixed.
    res = lb_sedimentation.run(workdir=tmp_path)
    assert res["passed"], res

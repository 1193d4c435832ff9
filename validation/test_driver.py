"""build/bin/liggghts is the stock driver plus the bundle's styles."""
import shutil
from pathlib import Path

import pytest

from common import DRIVER, error_line, run_liggghts

TUTORIALS = Path("/usr/share/doc/liggghts/examples/LIGGGHTS/Tutorials_public")


def test_help_lists_bundle_styles(tmp_path):
    import subprocess
    out = subprocess.run([str(DRIVER), "-h"], capture_output=True, text=True, cwd=tmp_path, timeout=60).stdout
    # the bundle's block (before LIGGGHTS's banner) lists each style on its own line under
    # its kind: compare whole names per section, so that "sphdem" (the pair style) is not
    # found inside "sphdem/fluid"
    head, sep, rest = out.partition("LIGGGHTS (Version")
    assert sep and "Fluid styles of this bundle" in head, out[:2000]
    sections, current = {}, None
    for line in head.splitlines():
        if line.startswith("* "):
            current = sections.setdefault(line[2:].rstrip(":"), [])
        elif line.strip() and current is not None:
            current.append(line.strip())
    assert sections == {"Fix styles": ["lbm/couple/ladd", "lbm/fluid", "sphdem/couple", "sphdem/fluid",
                                       "sphdem/inlet", "sphdem/outlet", "sphdem/wall"],
                        "Pair styles": ["lbm/lubricate", "sphdem"],
                        "Compute styles": ["fluids/atom"]}, head
    assert "Command line options" in rest  # LIGGGHTS's own help follows


@pytest.mark.parametrize("ranks", [1, 2])
def test_stock_tutorial_runs_unchanged(tmp_path, ranks):
    """LIGGGHTS's packing tutorial (Debian liggghts-doc) runs through our driver."""
    src = TUTORIALS / "packing"
    if not src.exists():
        pytest.fail(f"{src} missing: the liggghts-doc package is part of `make setup`")
    work = tmp_path / "packing"
    shutil.copytree(src, work)
    _, proc, _ = run_liggghts(work / "in.packing", ranks=ranks, workdir=work, timeout=600)
    assert "Loop time" in proc.stdout
    assert error_line(proc.stdout) is None


def test_styles_survive_clear(tmp_path):
    """`clear` rebuilds Modify and Force; the bundle's styles must still be known."""
    body = (Path(__file__).parent / "small_box.py")
    from small_box import script
    # the second script uses a compute of the bundle too: compute styles are re-registered as well
    text = script(steps="2") + "\nclear\n" + script(steps="2", extra="compute fa sph fluids/atom fl")
    path = tmp_path / "in.clear"
    path.write_text(text)
    _, proc, _ = run_liggghts(path, workdir=tmp_path, check=False, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and error_line(out) is None, out[-2000:]
    assert out.count("Loop time") == 2

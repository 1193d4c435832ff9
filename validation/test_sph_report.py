"""What fix sphdem/fluid tells the user without the docs: the numbers its keywords became (at
setup) and, with `progress S`, a progress line every S wall seconds."""
import re

from common import run_liggghts
from small_box import script


def test_setup_prints_h_sound_speed_and_the_binding_limit(tmp_path):
    # the small box: h = 3e-4 m, c0 = 3 m/s, B = rho0 c0^2/7 = 1285.71 Pa; Courant 0.6 h/v_sig
    # with v_sig = c0 + |u| = 3.018 (the grain's start): 5.963e-5 s; t_d/5 = 7.80e-5 s
    (tmp_path / "in.sb").write_text(script())
    _, proc, _ = run_liggghts(tmp_path / "in.sb", workdir=tmp_path, timeout=120)
    line = next(l for l in proc.stdout.splitlines() if l.startswith("Fix sphdem/fluid (id fl): h_min"))
    for w in ("h_min 0.0003", "sound speed c0 3 (B 1285.71, gamma 7)", "bound by Courant (0.6 h/v_sig)",
              "Courant 5.96307e-05", "drag relaxation 7.80275e-05", "coupled drag none", "1e-05 is 17% of it"):
        assert w in line, line


def test_progress_line(tmp_path):
    text = script(steps="3000").replace("sphdem/fluid rho0", "sphdem/fluid progress 0.05 rho0")
    (tmp_path / "in.p").write_text(text)
    _, proc, _ = run_liggghts(tmp_path / "in.p", workdir=tmp_path, timeout=300)
    lines = [l for l in proc.stdout.splitlines() if l.startswith("Fix sphdem/fluid (id fl): step ")]
    assert lines, proc.stdout[-2000:]
    m = re.match(r".*step (\d+) of (\d+) \((\d+)%\), simulated time ([-0-9.e]+), .* simulated per wall second, "
                 r"about (\d+) s left in this run", lines[-1])
    assert m, lines[-1]
    assert 0 < int(m.group(1)) <= int(m.group(2))

"""compute fluids/atom: a fix's per-atom columns in atom-style variables.

In a LIGGGHTS formula f_ID[i] is the fix's global vector element i whenever the fix has one, so
`variable p atom f_fl[2]` is not the per-atom pressure; `variable p atom c_fa[2]` of `compute fa
all fluids/atom fl` is. The checks compare, atom by atom, what the variable gives with the fix's
own per-atom column written by dump custom (the reference LIGGGHTS already reads correctly)."""
import numpy as np
import pytest

from common import error_of, run_liggghts
from small_box import script

# per-atom: the fluid's pressure (fix sphdem/fluid column 2) and the grain's fluid force z
# (fix sphdem/couple column 3); what an atom-style variable makes of f_fl[2] (the global largest
# speed); the grain's fluid force in a formula a user would write, 2 F_z
EXTRA = """
compute      fa sph fluids/atom fl
compute      fc grain fluids/atom cpl
variable     p atom c_fa[2]
variable     pglobal atom f_fl[2]
variable     fz atom 2*c_fc[3]
dump         d all custom 20 atoms.dump id type c_fa[2] f_fl[2] v_p v_pglobal c_fc[3] f_cpl[3] v_fz
dump_modify  d sort id
"""


def last_frame(path):
    lines = path.read_text().splitlines()
    start = max(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[start].split()[2:]
    rows = np.array([[float(w) for w in l.split()] for l in lines[start + 1:]])
    return {c: rows[:, k] for k, c in enumerate(cols)}


@pytest.mark.parametrize("ranks", [1, 2])
def test_variable_reads_the_fixes_per_atom_columns(tmp_path, ranks):
    (tmp_path / "in.box").write_text(script(extra=EXTRA, steps="20"))
    wd, proc, _ = run_liggghts(tmp_path / "in.box", workdir=tmp_path, ranks=ranks)
    f = last_frame(wd / "atoms.dump")
    fluid = f["type"] > 1
    grain = f["type"] == 1
    # the compute's column is the fix's, value for value (a copy: exact), and so is the variable
    assert np.array_equal(f["c_fa[2]"][fluid], f["f_fl[2]"][fluid])
    assert np.array_equal(f["v_p"][fluid], f["f_fl[2]"][fluid])
    # a hydrostatic box: the pressures are not all equal (so the comparison says something)
    assert np.ptp(f["f_fl[2]"][fluid]) > 10.0
    # atoms outside the compute's group read 0 (the grain is not in group sph)
    assert np.all(f["c_fa[2]"][grain] == 0.0)
    # the grain's coupling column through the formula (the dump prints 6 digits: 1e-5 apart at most)
    assert abs(f["f_cpl[3]"][grain][0]) > 1e-10
    assert np.allclose(f["v_fz"][grain], 2 * f["f_cpl[3]"][grain], rtol=1e-5, atol=0)
    # what LIGGGHTS makes of f_fl[2] in a formula: one value for every atom (the global vector's
    # largest speed), the reason for the compute; if LIGGGHTS ever reads it per atom, the docs
    # of the three fixes need changing
    assert np.ptp(f["v_pglobal"]) == 0.0


def test_bad_input(tmp_path):
    base = dict(steps="1")
    line = error_of(tmp_path, script(extra="compute fa sph fluids/atom nosuchfix", **base))
    assert "Compute fluids/atom (id fa)" in line and "fix 'nosuchfix' does not exist" in line, line
    line = error_of(tmp_path, script(extra="compute fa sph fluids/atom grav", **base))
    assert "Compute fluids/atom (id fa)" in line and "'grav'" in line and "no per-atom output" in line, line
    line = error_of(tmp_path, script(extra="compute fa sph fluids/atom", **base))
    assert "Compute fluids/atom (id fa)" in line and "exactly the ID of a fix" in line, line
    line = error_of(tmp_path, script(extra="compute fa sph fluids/atom fl extra", **base))
    assert "Compute fluids/atom (id fa)" in line and "exactly the ID of a fix" in line, line

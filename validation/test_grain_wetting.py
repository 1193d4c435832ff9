"""The grains' contact angle at the liquid's free surface (fix sphdem/couple `capillary SIGMA
peratomtype` with `interface yes`): in.grain_wetting at its own (CI) size, validation/grain_wetting.py."""
import math

import numpy as np
import pytest

import grain_wetting as gw

TREST = 0.05  # the last quarter of it averaged: the grains still move at up to 1 mm/s about their rest


def test_grains_rest_where_phi_is_one_plus_cos_over_two_on_one_and_two_ranks(tmp_path):
    """Neutrally buoyant grains at 60, 90, 120 degrees released 0.3 mm above a resting pool's
    free surface (no gravity) come to rest where the liquid's share phi of their kernel is
    (1 + cos theta)/2: the angle acos(2 phi - 1) within 1 degree of theta (the model's own
    offset, from the wetting energy's 1/eps over the grain's smear, is 0.35 degrees at 60 and
    120; measured 59.87, 90.00, 120.18). The rest height against the model's (the lattice's
    sums, the surface undisturbed) within 0.1 mm, a tenth of h_c (measured 0.05 mm at 60).
    On 2 ranks (the 120 degree grain's column is cut by the ranks' boundary) the same dump to
    its printed precision (6 digits; measured identical)."""
    nrest = round(TREST / (0.3 * 1.5 * gw.DX / 3.0))
    one, _ = gw.run(tmp_path / "one", 1, trest=TREST, tpull=0)
    two, _ = gw.run(tmp_path / "two", 2, trest=TREST, tpull=0)
    pred = gw.predictions()
    rest = gw.rest_angles(one, nrest)
    for angle, r in rest.items():
        print(f"{angle:.0f} degrees: phi {r['phi']:.5f}, implied {r['implied_angle']:.3f}, z {r['z_rest'] * 1e3:.4f} mm "
              f"(model {pred[angle]['z_rest'] * 1e3:.4f}), last speed {r['speed']:.2e} m/s")
        assert abs(r["implied_angle"] - angle) < gw.ANGLE_TOL
        assert abs(r["z_rest"] - pred[angle]["z_rest"]) < 0.1 * gw.HC
    for t in one:
        a, b = one[t][:, 1:], two[t][:, 1:]
        assert a.shape == b.shape
        scale = np.abs(a).max(axis=0) + 1e-300
        assert np.all(np.abs(a - b).max(axis=0) <= 1e-5 * scale), t


@pytest.mark.long  # started first (conftest.py)
def test_detachment_energy_and_the_hold_of_a_dense_hydrophobic_grain(tmp_path):
    """The liquid held in place (the flat interface of the sharp picture). The work to pull each
    grain from its rest to the interface's nearer end against the wetting and interface forces
    against sigma pi R^2 (1 - |cos theta|)^2 within 10% (the model's own value is 2% below at
    60 and 120; an error of 1% in phi along the path is 8% of the energy there: measured -4.3%,
    +0.2%, -0.2%). Two 120 degree grains under their weight m g ramped in over 0.12 s: at
    0.8 of the model's largest hold (density 44,000 kg/m3) it stays in the interface, at 1.2
    it sinks to the bulk (phi = 1)."""
    pred = gw.predictions()
    vg = math.pi / 6.0 * gw.D ** 3
    rho_star = pred[gw.HEAVY_ANGLE]["hold"] / (vg * gw.G)
    nrest = round(gw.TREST / (0.3 * 1.5 * gw.DX / 3.0))
    data, _ = gw.run(tmp_path, 1, trest=gw.TREST, tpull=gw.TPULL, vpull=gw.VPULL, held=1, g=gw.G,
                     rho5=0.8 * rho_star, rho6=1.2 * rho_star)
    for angle, r in gw.detachment(data, nrest).items():
        assert r["reached_end"], angle
        sharp = gw.sharp_energy(angle)
        print(f"{angle:.0f} degrees: work {r['work']:.4e} J, sharp {sharp:.4e}, error {r['work'] / sharp - 1:+.4f} "
              f"(model {pred[angle]['energy']:.4e}); SPH share {r['work_sph']:.3e}, drag {r['work_drag']:.3e}")
        assert abs(r["work"] / sharp - 1.0) < gw.ENERGY_TOL
    light, heavy = data[5], data[6]
    print(f"hold {pred[gw.HEAVY_ANGLE]['hold']:.4e} N (density {rho_star:.0f}): at 0.8 phi max {light[:, 7].max():.4f}, "
          f"z end {light[-1, 1] * 1e3:.3f} mm; at 1.2 phi max {heavy[:, 7].max():.4f}, z end {heavy[-1, 1] * 1e3:.3f} mm")
    assert light[:, 7].max() < 1.0 and light[-1, 1] > gw.ZS - 2 * gw.HC
    assert heavy[:, 7].max() == 1.0 and heavy[-1, 1] < gw.ZS - 2 * gw.HC


def test_free_liquid_with_its_surface_tension_holds_a_grain_pulled_out_on_one_and_two_ranks(tmp_path):
    """The liquid free under gravity with its own surface tension (pair sphdem surface_tension,
    the CSF at the same sigma), the 120 degree grain alone in its column. It rests under its
    weight less buoyancy at the model's implied angle (the lattice's sums with (1 - phi) rho V g:
    119.48 degrees; measured 119.31 over 0.08 s, within 1 degree of theta); pulled out at 20
    mm/s the work against the wetting and interface forces is the held model's energy (the
    surface is flat at the rest and at the end, so a quasi-static pull does the same work
    whatever the surface does between: docs/theory.md), against the sharp interface within 10%
    (at 10 mm/s: +1.3%). The rest on 2 ranks the same to the dump's 6 digits."""
    trest, vpull = 0.03, 0.02
    nrest = round(trest / (0.3 * 1.5 * gw.DX / 3.0))
    one, _ = gw.run_free(tmp_path / "one", 1, only=4, trest=trest, tpull=0.09, vpull=vpull)
    two, _ = gw.run_free(tmp_path / "two", 2, only=4, trest=trest / 2, tpull=0)  # the first half of the rest
    pred = gw.predictions(gw.G)[120.0]
    r = gw.rest_angles(one, nrest)[120.0]
    model_angle = math.degrees(math.acos(2 * pred["phi_rest"] - 1))
    print(f"rest: phi {r['phi']:.5f}, implied {r['implied_angle']:.3f} (model {model_angle:.3f}), "
          f"z {r['z_rest'] * 1e3:.4f} mm (model {pred['z_rest'] * 1e3:.4f})")
    assert abs(r["implied_angle"] - 120.0) < gw.ANGLE_TOL
    assert abs(r["z_rest"] - pred["z_rest"]) < 0.1 * gw.HC
    d = gw.detachment(one, nrest, bulk=True)[120.0]
    assert d["reached_end"]
    sharp = gw.sharp_energy(120.0)
    print(f"work {d['work']:.4e} J, sharp {sharp:.4e} ({d['work'] / sharp - 1:+.4f}), model {pred['energy']:.4e} "
          f"({d['work'] / pred['energy'] - 1:+.4f}); SPH share {d['work_sph']:.3e}, drag {d['work_drag']:.3e}")
    assert abs(d["work"] / sharp - 1.0) < gw.ENERGY_TOL
    a = one[4][one[4][:, 0] <= round(nrest / 2), 1:]
    b = two[4][:, 1:]
    assert a.shape == b.shape
    scale = np.abs(a).max(axis=0) + 1e-300
    assert np.all(np.abs(a - b).max(axis=0) <= 1e-5 * scale)


@pytest.mark.long  # started first (conftest.py)
def test_free_liquid_holds_a_dense_hydrophobic_grain_at_0_8_of_the_largest_hold_and_not_at_1_2(tmp_path):
    """The liquid free under gravity with its own surface tension (the CSF), a 120 degree grain
    alone in its column under its weight m g ramped in over 0.12 s. The grain's energy acts on
    the liquid as a pressure on its free surface (docs/theory.md): the model's equilibrium in
    the free surface, the energy minimised over the surface's height (linearised,
    grain_wetting.free_surface_hold), holds up to 0.99 of the held surface's largest load; at
    0.8 of it the grain rests 0.124 mm below zs at phi 0.575. Measured: it stays (phi below 0.9,
    above the bulk) through 0.25 s, its mean height over the last 0.05 s (one period of its
    oscillation in the interface, +-0.03 mm) within h_c/20 = 0.05 mm of the model's and its mean
    phi within 0.02 (measured: see the print); with the reaction in the kernel's interior (the
    suction) it went down to 0.30-0.47 mm below zs by 0.2-0.25 s and sank at 0.31 s. At 1.2 of
    the load it sinks (phi above 0.9, into the bulk) within 0.15 s."""
    dt = 0.3 * 1.5 * gw.DX / 3.0
    vg = math.pi / 6.0 * gw.D ** 3
    rho_star = gw.predictions()[gw.HEAVY_ANGLE]["hold"] / (vg * gw.G)
    model = gw.free_surface_hold(0.8)
    t_light, t_heavy, window = 0.25, 0.15, 0.05
    light, _ = gw.run_free(tmp_path / "light", 1, only=5, trest=t_light, tpull=0, rho5=0.8 * rho_star)
    heavy, _ = gw.run_free(tmp_path / "heavy", 1, only=6, trest=t_heavy, tpull=0, rho6=1.2 * rho_star)
    r, s = light[5], heavy[6]
    late = r[:, 0] * dt > t_light - window
    z_mean, phi_mean = float(r[late, 1].mean()) - gw.ZS, float(r[late, 7].mean())
    print(f"0.8: phi max {r[:, 7].max():.4f}, last {window} s: z - zs {z_mean * 1e3:+.4f} mm "
          f"(model {model['z'] * 1e3:+.4f}, spread {np.ptp(r[late, 1]) * 1e3:.3f} mm), phi {phi_mean:.4f} "
          f"(model {model['phi']:.4f}); free hold {model['hold'] / model['held_hold']:.3f} of the held; "
          f"1.2: phi max {s[:, 7].max():.4f}, z end - zs {(s[-1, 1] - gw.ZS) * 1e3:+.3f} mm")
    assert r[:, 7].max() < 0.9 and r[-1, 1] > gw.ZS - 2 * gw.HC
    assert abs(z_mean - model["z"]) < 0.05 * gw.HC
    assert abs(phi_mean - model["phi"]) < 0.02
    assert s[:, 7].max() > 0.9 and s[-1, 1] < gw.ZS - 2 * gw.HC

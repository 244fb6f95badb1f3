"""The statistical checks of `les validate`, on analytic surface-layer statistics.

Reference: the log law U = (u*/κ) ln(z/z0) has Φ_m = (κz/u*) dU/dz = 1 exactly and the
stationary neutral channel with a free-slip top has total stress u*²(1 − z/H)
(momentum balance with F = u*²/H); a k^(−5/3) spectrum has slope −5/3.
"""

import numpy as np

from les.compact import z_operator
from les.sgs import KAPPA
from les.validate import evaluate, format_table, validation_config


def _analytic(u_star=0.3, z0=0.1, H=500.0, nz=33):
    z = np.linspace(0, H, nz)
    dz = z[1]
    zz = np.maximum(z, dz / 2)
    U = u_star / KAPPA * np.log(zz / z0)
    kx = 2 * np.pi * np.arange(65) / 1000.0
    kx[0] = kx[1] / 2
    return dict(z=z, U=U, dUdz=u_star / (KAPPA * np.where(z > 0, z, 1.0)),
                uu=np.full(nz, (2.0 * u_star) ** 2), ww=np.full(nz, (1.0 * u_star) ** 2),
                uw=-0.7 * u_star ** 2 * (1 - z / H), tau13=-0.3 * u_star ** 2 * (1 - z / H),
                kx=kx, E_u=np.stack([kx ** -1.0, kx ** (-5 / 3)]),
                z_spectra=np.array([10.0, 100.0]), wall_stress=-u_star ** 2), dz


def test_checks_pass_on_the_log_law():
    """Every check passes on exact log-law statistics: wall stress ratio 1.000, total-stress
    deviation 0, log-law error 0, Φ_m = 1.00, σ_u/u* = 2.00, σ_w/u* = 1.00, slope −1.67 from
    the spectrum at 0.2 H (the k^-1 spectrum at 10 m is not used)."""
    st, dz = _analytic()
    checks = evaluate(st, 0.3, 0.1, 500.0, dz)
    assert all(c.passed for c in checks), format_table(checks)
    vals = {c.name.split(" ")[0]: c.value for c in checks}
    assert vals["wall"] == "1.000"
    assert vals["Phi_m"] == "1.00..1.00"
    assert [c.value for c in checks][-1].startswith("-1.67 (z = 100 m")


def test_checks_fail_outside_the_bands():
    """A 10 % low wall stress, a 20 % fast profile and σ_w = 0.5 u* fail their checks."""
    st, dz = _analytic()
    st["wall_stress"] = -0.9 * 0.09
    st["U"] = st["U"] * 1.2
    st["ww"] = st["ww"] * 0.25
    failed = {c.name.split(" ")[0] for c in evaluate(st, 0.3, 0.1, 500.0, dz) if not c.passed}
    assert {"wall", "U", "sigma_w/u*"} <= failed


def test_phi_m_from_the_compact_derivative():
    """The statistics file's dU/dz comes from the compact z derivative: on the log law it
    gives Φ_m within 5 % of 1 in 0.05–0.2 H on the validation grid (Δz = 15.6 m; measured
    0.966 at z = 2Δz, then 1.021, 0.989, 1.005, 0.998 — the log profile's curvature near
    the wall is what the sixth-order stencil misses)."""
    cfg = validation_config("unused")
    g = cfg.grid
    z = g.z
    U = 0.3 / KAPPA * np.log(np.maximum(z, g.dz / 2) / 0.1)
    dUdz = z_operator("d1", g.nz, g.lz, 1).apply(U)
    sel = (z >= 0.05 * g.lz) & (z <= 0.2 * g.lz)
    phi = KAPPA * z[sel] / 0.3 * dUdz[sel]
    np.testing.assert_allclose(phi, 1.0, atol=0.05)
    assert np.abs(phi[2:] - 1).max() < 0.012


def test_validate_quick_pipeline(tmp_path, capsys):
    """`les validate --quick` runs the smoke case end to end and writes the 8-row table (the
    momentum budget from the run's U(z) series included; exit status 1 = some statistical
    check failed, as expected for 20 steps on 16×8×13)."""
    from les.cli import main
    code = main(["validate", "--quick", "--quiet", "--output", str(tmp_path / "v")])
    assert code in (0, 1)
    table = (tmp_path / "v" / "validation.md").read_text()
    assert table.count("\n| ") == 9  # header + 8 checks
    assert "momentum budget" in table
    assert "wall stress / u*^2" in capsys.readouterr().out

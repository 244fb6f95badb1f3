"""The seed paper's matrix and claims as data (issue 19)."""

import numpy as np
import pytest

from gustenv.analysis.claims import CLAIMS, VERDICTS, Finding, evaluate
from gustenv.analysis.paper import (MATRIX, SEEDS, flies, paper_case, select_aircraft,
                                    select_cases)
from gustenv.analysis.results import (Results, RunData, dimensional_increment_pdf,
                                      envelope_extents, pooled_envelope)

# docs/verification.md item 32: the seed paper's table 3 (case, U10 [m/s], I10 [%], Y(t=0) [m], model)
TABLE3 = """L11 5.05 8.87 0 LES
L12 5.05 8.87 10 LES
L13 5.05 8.87 50 LES
L14 5.05 8.87 200 LES
L15 5.05 8.87 -200 LES
L21 5.41 10.74 0 LES
L22 5.41 10.74 10 LES
L23 5.41 10.74 50 LES
L24 5.41 10.74 200 LES
L25 5.41 10.74 -200 LES
L31 4.74 12.73 0 LES
L32 4.74 12.73 10 LES
L33 4.74 12.73 50 LES
L34 4.74 12.73 200 LES
L35 4.74 12.73 -200 LES
K1 5.05 8.87 - Kaimal
K2 5.41 10.74 - Kaimal
K3 4.74 12.73 - Kaimal
VK1 5.05 8.87 - vonKarman
VK2 5.41 10.74 - vonKarman
VK3 4.74 12.73 - vonKarman"""


def test_matrix_is_table_3():
    """docs/verification.md item 32: 21 cases in the paper's order with its U10, TI and Y."""
    source = {"LES": "les", "Kaimal": "kaimal", "vonKarman": "vonkarman"}
    rows = [line.split() for line in TABLE3.splitlines()]
    assert [c.name for c in MATRIX] == [r[0] for r in rows]
    for c, (name, u10, ti, y, model) in zip(MATRIX, rows):
        assert c.U10 == pytest.approx(float(u10), abs=1e-9)
        assert c.TI == pytest.approx(float(ti), abs=1e-9)
        assert c.y0 == (0.0 if y == "-" else float(y))
        assert c.source == source[model]
        assert c.seed == (-1 if c.source == "les" else SEEDS[c.case])
    assert [flies(c, "stiff") for c in MATRIX].count(True) == 15
    assert all(flies(c, "flexible") for c in MATRIX)


def test_selection_by_pattern_and_bad_names():
    assert [c.name for c in select_cases("L2*,VK*")] == ["L21", "L22", "L23", "L24", "L25",
                                                         "VK1", "VK2", "VK3"]
    assert len(select_cases(None)) == 21
    with pytest.raises(ValueError, match="matches no case; valid: L11"):
        select_cases("L9*")
    with pytest.raises(ValueError, match="valid: L11"):
        paper_case("K4")
    assert select_aircraft("stiff,flexible,stiff") == ("stiff", "flexible")
    with pytest.raises(ValueError, match="valid: flexible, stiff, sharpy"):
        select_aircraft("rigid")


def _run(case, aircraft="flexible", seconds=120.0, oop=-1700.0, torsion=3.5, ip=370.0,
         amp=1.0, seed=0, climb=0.0, turn=0.0):
    """A synthetic flight: loads = mean + amp x (random walk filtered to ~1 Hz)."""
    c = paper_case(case)
    rng = np.random.default_rng(seed)
    dt = 0.025
    t = np.arange(int(seconds / dt) + 1) * dt
    n = t.size
    noise = np.array([np.convolve(rng.standard_normal(n + 40), np.ones(40) / 40, "valid")[:n]
                      for _ in range(4)])
    loads = np.zeros((n, 2, 3))
    loads[:, 0, 0] = torsion + 2 * amp * noise[0]
    loads[:, 0, 1] = oop + 60 * amp * noise[1]
    loads[:, 0, 2] = ip - 20 * amp * (noise[2] + noise[0])
    noise = noise[3]
    pos = np.column_stack([-5 * t, turn * t**2, 10 + climb * t / t[-1]])
    arrays = {"t": t, "root_loads": loads, "position": pos,
              "heading": np.pi + turn * t / 10, "wind": np.column_stack([5 + amp * noise,
                                                                        0 * t, 0 * t]),
              "root_loads_sharpy": loads}
    return RunData(aircraft, case, c.source, c.case, "completed", "", arrays)


def test_every_claim_has_a_rule_and_is_not_comparable_without_flights():
    """Each claim carries the paper's statement, a verdict rule and a function; with no
    flights every verdict is "not comparable" with the reason (nothing guessed)."""
    ids = [c.id for c in CLAIMS]
    assert len(ids) == len(set(ids)) >= 25
    for need in ("mean-ip-physical", "mean-ip-sharpy", "diff58-std", "diff58-extent",
                 "diff58-peak", "kaimal-jumps", "stiff-oop-range", "torsion-psd"):
        assert need in ids
    for c, f in evaluate(Results()):
        assert c.statement and c.rule and callable(c.compute)
        assert f.verdict == "not comparable" and f.note


def test_verdict_rules_can_fail():
    """Synthetic flights at the paper's mean loads reproduce the mean-load claims; shifted
    ones differ; a VK set that is not the quietest makes vk-smallest differ."""
    good = Results([_run("VK2", amp=0.3), _run("K2", seed=1), _run("L21", seed=2)])
    verdicts = {c.id: f.verdict for c, f in evaluate(good)}
    assert verdicts["mean-oop"] == "reproduced"
    assert verdicts["mean-torsion"] == "reproduced"
    assert verdicts["mean-ip-sharpy"] == "reproduced"
    bad = Results([_run("VK2", oop=-1400.0, ip=100.0, torsion=9.0)])
    verdicts = {c.id: f.verdict for c, f in evaluate(bad)}
    assert verdicts["mean-oop"] == verdicts["mean-ip-physical"] == "differs"
    assert verdicts["mean-torsion"] == "differs"
    runs = []
    for k, case in enumerate(("mild", "regular", "severe")):
        d = k + 1
        runs += [_run(f"L{d}1", amp=2.0 * d, seed=10 + k), _run(f"K{d}", amp=1.0 * d, seed=20 + k),
                 _run(f"VK{d}", amp=0.2 * d, seed=30 + k)]
    ordered = {c.id: f for c, f in evaluate(Results(runs))}
    assert ordered["vk-smallest"].verdict == "reproduced"
    assert ordered["envelope-growth"].verdict == "reproduced"
    assert ordered["les-twice-kaimal"].verdict in ("reproduced", "differs")
    swapped = [_run(r.case, amp={"les": 0.2, "kaimal": 1.0, "vonkarman": 3.0}[r.source],
                    seed=i) for i, r in enumerate(runs)]
    assert {c.id: f for c, f in evaluate(Results(swapped))}["vk-smallest"].verdict == "differs"
    with pytest.raises(ValueError, match="verdict must be one of"):
        Finding("maybe", "-")
    assert set(VERDICTS) == {"reproduced", "differs", "not comparable"}


def test_pooled_envelope_is_the_hull_of_all_flights():
    """Two flights whose (torsion, OOP) points fill the squares [0,1]^2 and [1,2]x[0,1]: the
    pooled hull is the 2 x 1 rectangle (area 2, extents 2 and 1), not either square."""
    a, b = _run("L21"), _run("L22")
    g = np.random.default_rng(1).random((2, a.t.size, 2))
    for r, off in ((a, 0.0), (b, 1.0)):
        r.arrays["root_loads"][:, 0, 0] = g[int(off), :, 0] + off
        r.arrays["root_loads"][:, 0, 1] = g[int(off), :, 1]
        r.arrays["root_loads"][:4, 0, :2] = [[off, 0], [off + 1, 0], [off + 1, 1], [off, 1]]
    env = pooled_envelope([a, b], "torsion", "OOP")
    assert env.area == pytest.approx(2.0, rel=1e-9)
    assert envelope_extents(env) == pytest.approx((2.0, 1.0))


def test_dimensional_increment_pdf():
    """Gaussian increments of std 0.05 m/s: the PDF (per m/s) integrates to 1, std 0.05,
    kurtosis 3, and P(|d| > 0.1) = the Gaussian's 4.55 %; Laplace increments of the same std
    have kurtosis 6 and, beyond 3 std, about 2.9x the Gaussian's tail (exp(-3 sqrt 2) vs
    0.27 %) — the paper's heavy tails."""
    rng = np.random.default_rng(0)
    walk = np.cumsum(rng.normal(0, 0.05, 400_000))
    p = dimensional_increment_pdf(walk, threshold=0.1)
    width = p["centres"][1] - p["centres"][0]
    assert p["pdf"].sum() * width == pytest.approx(1.0, rel=1e-9)
    assert p["std"] == pytest.approx(0.05, rel=0.01)
    assert p["kurtosis"] == pytest.approx(3.0, abs=0.05)
    assert p["tail"] == pytest.approx(0.0455, rel=0.05)
    assert p["tail_gaussian"] == pytest.approx(0.0455, rel=0.01)
    lap = dimensional_increment_pdf([np.cumsum(rng.laplace(0, 0.05 / np.sqrt(2), 200_000))
                                     for _ in range(2)], threshold=0.15)
    assert lap["kurtosis"] == pytest.approx(6.0, rel=0.1)
    assert lap["tail"] / lap["tail_gaussian"] == pytest.approx(np.exp(-3 * np.sqrt(2)) / 0.0027,
                                                               rel=0.15)

"""`activeseat reproduce`: a quick run as a real process, its results checked for consistency."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import activeseat as a
from activeseat import _core, reproduce
from activeseat.params import data_dir

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = data_dir() / "controllers" / "default.toml"


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "activeseat.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=900,
    )


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = _cli("reproduce", "--quick", "--no-progress", "--out", str(out), cwd=out)
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "results.json").read_text()), proc.stdout


def _band(freqs, lo=2.5, hi=3.0):
    f = np.asarray(freqs)
    return (f >= lo - 1e-9) & (f <= hi + 1e-9)


def test_reduction_ratio_recomputed_from_the_curves(quick_run):
    _, res, _ = quick_run
    s1 = res["scenario1_stepped_sine"]
    f = np.asarray(s1["frequency_hz"])
    t_act = np.asarray(s1["curves"][reproduce.ACTIVE]["magnitude"])
    for key, base in (("seat", reproduce.SEAT), ("damper", reproduce.DAMPER)):
        t_pas = np.asarray(s1["curves"][base]["magnitude"])
        r = 100.0 * (t_pas - t_act) / t_pas  # eq. (47), written out independently
        np.testing.assert_allclose(s1[f"reduction_vs_{key}_percent"], r, rtol=1e-12, atol=1e-9)
        band = s1[f"band_vs_{key}"]
        np.testing.assert_allclose(band["frequency_hz"], f[_band(f)])
        assert band["min_percent"] == pytest.approx(r[_band(f)].min(), abs=1e-9)
        assert band["max_percent"] == pytest.approx(r[_band(f)].max(), abs=1e-9)
    # The band holds the three points the headline figure is measured at.
    assert len(s1["band_vs_seat"]["frequency_hz"]) >= 3


def test_peaks_and_headline_flags_are_consistent(quick_run):
    _, res, _ = quick_run
    s1 = res["scenario1_stepped_sine"]
    f = np.asarray(s1["frequency_hz"])
    for c in s1["curves"].values():
        m = np.asarray(c["magnitude"])
        assert c["peak"] == pytest.approx(m.max())
        assert c["peak_frequency_hz"] == pytest.approx(f[np.argmax(m)])
    head = {h["name"]: h for h in res["headline"]}
    r_seat = s1["band_vs_seat"]["min_percent"]
    assert head["R(2.5–3 Hz) vs conventional seat"]["met"] == (r_seat >= 75.0)
    peak_ok = s1["curves"][reproduce.ACTIVE]["peak"] <= s1["curves"][reproduce.SEAT]["peak"]
    assert head["peak T over 0.5–10 Hz, active ≤ conventional seat"]["met"] == peak_ok
    x = res["scenario2_random"]["runs"][reproduce.ACTIVE]["max_abs_deformation_m"]
    assert head["scenario 2: peak |x| ≤ x_max"]["met"] == (x <= res["limits"]["x_max_m"])
    worst = s1["worst_vertex"]["by_band_transmissibility"]
    band_max = max(v["band_max"] for v in s1["vertices"].values())
    assert s1["vertices"][worst]["band_max"] == band_max


def test_comfort_headline_within_the_papers_band(quick_run):
    """The paper's headline (R = 80–82 % at 2.5–3 Hz against the conventional seat, Sec. 5) holds
    for the shipped default: on the fundamental within 78–86 % (measured 80.0–82.2 %), and on the
    total r.m.s., which also counts the friction harmonics, within 70–78 % (measured 73.2–74.1 %).
    A regression of the shipped design (a scale error in K, a lost feed-forward) fails here."""
    _, res, _ = quick_run
    s1 = res["scenario1_stepped_sine"]
    band = s1["band_vs_seat"]
    assert 78.0 <= band["min_percent"] and band["max_percent"] <= 86.0
    f = np.asarray(s1["frequency_hz"])
    t = res["stroke_safety"]["transmissibility"]
    act = np.asarray(t[reproduce.ACTIVE]["rms_ratio"])[_band(f)]
    seat = np.asarray(t[reproduce.SEAT]["rms_ratio"])[_band(f)]
    r_rms = 100.0 * (seat - act) / seat
    assert 70.0 <= r_rms.min() and r_rms.max() <= 78.0
    # The two measures agree where the output is not distorted (the passive seat: no feed-forward).
    np.testing.assert_allclose(
        t[reproduce.SEAT]["rms_ratio"], t[reproduce.SEAT]["fundamental"], rtol=0.02
    )


def test_stroke_section_from_real_simulations(quick_run):
    """The stroke-safety section runs every design on every input and seed, and its figures
    behave as physics says: the passive seat's stroke grows with the random level; the
    stroke-keeping law K(σ) touches the end stop on the EM classes no more than the paper's
    constant-K law (measured, 60 s × 5 seeds: 0 against 7 impacts)."""
    out, res, _ = quick_run
    st = res["stroke_safety"]
    labels = {reproduce.SEAT, reproduce.CONSTANT_K, reproduce.SCHEDULED, reproduce.FIXED}
    assert labels <= set(st["designs"])
    seeds = st["settings"]["seeds"]
    for inp in st["inputs"]:
        for d in st["designs"]:
            slot = st["runs"]["clean"][inp["label"]][d]
            n = 1 if inp["kind"] == "shock" else len(seeds)
            assert len(slot["per_seed"]) == n
            assert all(m["ok"] and m["peak_abs_x_m"] > 0.0 for m in slot["per_seed"])
    clean = st["runs"]["clean"]
    rnd = [i["label"] for i in st["inputs"] if i["kind"] == "random"]
    x_seat = [clean[lb][reproduce.SEAT]["worst"]["peak_abs_x_m"] for lb in rnd]
    assert np.all(np.diff(x_seat) > 0.0)
    for cls in st["settings"]["em_classes"]:
        impacts = {
            d: sum(m["impact_count"] for m in clean[cls][d]["per_seed"])
            for d in (reproduce.SCHEDULED, reproduce.CONSTANT_K)
        }
        assert impacts[reproduce.SCHEDULED] <= impacts[reproduce.CONSTANT_K]
    assert len(st["scheduled_K"]) == 2 and st["scheduled_certificate"] >= 1
    names = {r["name"] for r in st["headline"]}
    assert "R(2.5–3 Hz) vs conventional seat, fundamental" in names
    assert all(isinstance(r["met"], bool) for r in st["headline"])
    text = (out / "report.md").read_text()
    assert "## Stroke safety" in text and f"| {reproduce.SCHEDULED} |" in text


def test_limits_respected(quick_run):
    _, res, _ = quick_run
    lim = res["limits"]
    # |F_a| <= F_max follows from u_max = F_max / max k_u (math.md §1.4) through the lag.
    assert lim["u_max_V"] == pytest.approx(lim["F_max_N"] / 43.1825152, rel=1e-6)
    for group in (
        res["scenario2_random"]["runs"],
        res["robustness_perturbed"]["random"],
        *(e["runs"] for e in res["iso7096"].values()),
    ):
        for m in group.values():
            assert m["ok"]
            assert m["max_abs_actuator_force_N"] <= lim["F_max_N"] * (1 + 1e-9)
            assert m["within_force_limit"]
            assert m["within_stroke_limit"] == (m["max_abs_deformation_m"] <= lim["x_max_m"])
            assert 0.0 <= m["saturation_time_percent"] <= 100.0


def test_same_controller_stable_on_the_perturbed_plant(quick_run):
    _, res, _ = quick_run
    rob = res["robustness_perturbed"]
    assert rob["plant"] == "paper_perturbed"
    assert rob["random"][reproduce.ACTIVE]["settles"]
    assert rob["random"][reproduce.ACTIVE]["tail_to_drive_rms_ratio"] < 0.01


def test_delay_sweep_agrees_with_the_certificate(quick_run):
    _, res, _ = quick_run
    c = res["controller"]
    rows = {round(r["tau_s"], 9): r for r in res["delay_sweep"]["rows"]}
    design = rows[round(res["delay_sweep"]["design_tau_bar_s"], 9)]
    # The sweep's own Theorem-1 run at the design delay agrees with the level-1 certificate.
    assert design["certified"] == c["level1"]["certified"]
    assert design["certified_gamma"] == pytest.approx(c["level1"]["gamma"], rel=2e-2)
    # Its spectral abscissa at τ̄ is bounded by the level-3 check's maximum over its τ grid (a
    # separate code path over the same 32 vertices), and at τ = 0 it is the largest real part of
    # the eigenvalues of A + BK, computed here with numpy.
    f = _core.parse_controller_file((quick_run[0] / "controller.toml").read_text())
    assert design["max_real_root_per_s"] <= f.certificate.level3.max_real + 1e-6
    plant = a.load_params("paper_nominal")
    K = np.asarray(f.controller.K).reshape(1, 4)
    eig = max(
        np.linalg.eigvals(
            np.asarray(v.system.A) + np.asarray(v.system.B).reshape(4, 1) @ K
        ).real.max()
        for v in _core.enumerate_vertices(_core.full_box(f.design_spec, plant))
    )
    assert rows[0.0]["max_real_root_per_s"] == pytest.approx(eig, abs=1e-9)
    # Past the delay where the linear loop loses stability, the sweep says so.
    for r in rows.values():
        assert r["linear_stable_all_vertices"] == (r["max_real_root_per_s"] < 0)


def test_outputs_written(quick_run):
    out, res, stdout = quick_run
    for name in res["figures"]:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    text = (out / "report.md").read_text()
    assert "## Headline figures" in text and "| met |" in text
    for name in res["figures"]:
        assert f"({name})" in text
    f = _core.load_controller_file(str(out / "controller.toml"))
    np.testing.assert_array_equal(list(f.controller.K), res["controller"]["K"])
    assert "headline figures" in stdout


def test_vertex_plants_include_the_perturbed_case():
    nominal = a.load_params("paper_nominal")
    pert = a.load_params("paper_perturbed")
    spec = _core.full_box(a.synthesis.default_spec(nominal), nominal)
    plants = reproduce.vertex_plants(nominal, spec)
    assert len(plants) == 8
    match = [
        p
        for p in plants
        if p.driver_seat.m_d_kg == 52.0
        and p.suspension.k_s_N_per_m == 5400.0
        and p.suspension.c_s_N_s_per_m == 554.0
    ]
    assert len(match) == 1
    p = match[0]
    assert p.scissor.k_h_N_per_m == pytest.approx(pert.scissor.k_h_N_per_m)
    assert p.bouc_wen.c_h_N_s_per_m == pytest.approx(pert.bouc_wen.c_h_N_s_per_m)


def test_loads_a_controller_file(tmp_path):
    tiny = reproduce.ReproduceSettings(
        frequencies_hz=np.array([1.0, 2.5, 2.75, 3.0]),
        random_duration_s=8.0,
        random_levels_m_per_s2=(1.0,),
        em_classes=("EM5",),
        em_duration_s=8.0,
        delays_s=(0.01,),
        delay_frequencies_hz=(2.75,),
    )
    res = reproduce.run_reproduce(tmp_path, controller=DEFAULT, progress=False, settings=tiny)
    shipped = _core.load_controller_file(str(DEFAULT))
    assert res["controller"]["source"] == str(DEFAULT)
    assert res["controller"]["K"] == list(shipped.controller.K)
    assert res["controller"]["highest_certified_level"] == shipped.certificate.highest_level


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (None, "does not exist"),
        (lambda t: t.replace("[controller]", "[controller"), "controller"),
        (lambda t: t.replace("a_rho = 0.1\n", "a_rho = -0.1\n", 1), "a_rho"),
        (
            lambda t: t.replace("sample_time_s = 0.002", "sample_time_s = 0.001"),
            "controller.sample_time_s",
        ),
    ],
    ids=["missing", "malformed", "invalid_value", "sample_time"],
)
def test_bad_controller_file_is_a_clear_error(tmp_path, edit, needle):
    path = tmp_path / "ctrl.toml"
    if edit is not None:
        path.write_text(edit(DEFAULT.read_text()))
    proc = _cli(
        "reproduce",
        "--quick",
        "--no-progress",
        "--controller",
        str(path),
        "--out",
        str(tmp_path / "out"),
        cwd=tmp_path,
    )
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert needle in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out" / "results.json").exists()

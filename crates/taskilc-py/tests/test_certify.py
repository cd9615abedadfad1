"""Experiment.certify gives the numbers `taskilc certify` writes to certificate.json."""

import json

import numpy as np
import pytest

import taskilc


def test_certify_equals_the_cli(cli, tmp_path):
    out = tmp_path / "cert"
    cli("certify", "lissajous", "--about", "trial", 2, "--predict", 3, "--no-robustness",
        "--out", out)
    written = json.loads((out / "certificate.json").read_text())
    c = taskilc.Experiment.preset("lissajous").certify(about=2, predict=3, robustness=False)
    for key in ["verdict", "convergence", "spectral_radius", "norm", "appendix_a_bound", "phi",
                "predicted", "trial", "departs_at_trial"]:
        assert c[key] == written[key], key
    # the Lissajous run is not monotone in l2, and converges
    assert c["convergence"] == "asymptotic"
    assert c["norm"] > 1.0 > c["spectral_radius"]
    direction = c["growth_direction"]
    assert isinstance(direction["v_x"], np.ndarray)
    assert direction["v_x"].shape == direction["t_s"].shape == (3001,)
    np.testing.assert_allclose(direction["v_x"], written["growth_direction"]["v_x"])
    # the direction is a unit vector over every input
    norm = np.sqrt(np.sum(direction["v_x"] ** 2 + direction["v_y"] ** 2))
    assert abs(norm - 1.0) < 1e-9


def test_about_the_desired_motion_the_prediction_is_the_simulation():
    c = taskilc.Experiment.preset("lissajous").certify(
        about="desired", predict=4, boundary=False, robustness=False
    )
    for p in c["predicted"]:
        assert abs(p["predicted_rms_m"] - p["simulated_rms_m"]) < 1e-3 * p["simulated_rms_m"]


@pytest.mark.parametrize("about", [0, -1, "first", 2.5])
def test_a_bad_reference_is_refused(about):
    with pytest.raises(taskilc.ExperimentError, match="about"):
        taskilc.Experiment.preset("lissajous").certify(about=about)


def test_what_the_certificate_cannot_cover_is_refused(repo):
    word = taskilc.Experiment.load(repo / "experiments" / "handwriting-word.toml")
    with pytest.raises(taskilc.ExperimentError, match="contact.lift"):
        word.certify(predict=0, boundary=False, robustness=False)


def test_a_certifying_sweep_has_the_certificate_per_case():
    table = taskilc.sweep(
        {
            "base": "lissajous",
            "trials": 4,
            "certify": True,
            "grid": {"learning.phi": [4.0, 300.0]},
        },
        jobs=2,
    )
    for column in [
        "certificate",
        "spectral_radius",
        "lifted_norm",
        "predicts_convergence",
        "predicted_rms_error_m",
    ]:
        assert column in table.columns, column
    calm = table[table["learning.phi"] == 4.0]
    assert (calm["certificate"] == "asymptotic").all()
    assert (calm["spectral_radius"] < 1.0).all()
    # the linear model's first trial is the simulated one; its later ones, made from trial 1, within 25 %
    first = calm[calm["trial"] == 1].iloc[0]
    assert first["predicted_rms_error_m"] == pytest.approx(first["rms_error_m"], rel=1e-9)
    assert (abs(calm["predicted_rms_error_m"] / calm["rms_error_m"] - 1.0) < 0.25).all()
    # the verdicts agree with the simulated ones on these two cases
    for _, case in table.groupby("case"):
        assert case["predicts_convergence"].iloc[0] == case["converged"].iloc[0]

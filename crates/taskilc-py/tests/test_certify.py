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

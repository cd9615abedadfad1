"""The learning laws of the field from Python: a sweepable law field, and a law of your own with
the lifted model's passes, against the built-in law it restates."""

import numpy as np
import pytest

import taskilc


def test_the_laws_are_parameters():
    exp = taskilc.Experiment.preset("lissajous")
    for law in ["P", "PD", "norm-optimal", "gradient", "inverse"]:
        params = {"learning.law": law, "learning.trials": 2}
        if law in ("P", "PD"):
            params["learning.phi_p"] = 4.0
        result = exp.with_params(params).run(records="none")
        assert result.summary["computed"]["learning_law"] == law
        assert len(result.metrics) == 2


def test_a_python_law_with_the_adjoint_is_the_gradient_law():
    exp = taskilc.Experiment.preset("lissajous").with_params({"learning.trials": 3})
    seen = []

    def gradient(e, v, context):
        seen.append((context.trial, e.shape, v.shape))
        return v - 300.0 * context.apply_GT(e)

    mine = exp.run(law=gradient, records="none")
    builtin = exp.with_params({"learning.law": "gradient", "learning.beta": 300.0}).run(
        records="none"
    )
    np.testing.assert_allclose(
        [m["rms_error_m"] for m in mine.metrics],
        [m["rms_error_m"] for m in builtin.metrics],
        rtol=1e-12,
    )
    assert seen == [(1, (3001, 2), (3001, 2)), (2, (3001, 2), (3001, 2)), (3, (3001, 2), (3001, 2))]
    assert mine.summary["computed"]["learning_law"] == "python"


def test_the_passes_are_dual():
    exp = taskilc.Experiment.preset("lissajous").with_params({"learning.trials": 1})
    rng = np.random.default_rng(1)
    found = []

    def law(e, v, context):
        x = rng.standard_normal((context.learned, 2))
        y = rng.standard_normal((context.points, 2))
        found.append((np.sum(context.apply_G(x) * y), np.sum(x * context.apply_GT(y))))
        return v

    exp.run(law=law, records="none")
    (a, b), = found
    assert abs(a - b) < 1e-10 * abs(a)


def test_a_failing_law_stops_the_run_with_its_error():
    exp = taskilc.Experiment.preset("lissajous").with_params({"learning.trials": 3})

    def broken(e, v, context):
        raise KeyError("mine")

    with pytest.raises(KeyError, match="mine"):
        exp.run(law=broken)
    with pytest.raises(taskilc.ExperimentError, match="shape"):
        exp.run(law=lambda e, v, c: v[:10])
    with pytest.raises(taskilc.ExperimentError, match="law"):
        exp.run(law=3)


def test_a_python_law_is_refused_where_there_is_no_linear_model():
    # a pen that lifts between strokes switches its dynamics: no lifted model to give a law,
    # refused before any trial as the CLI refuses a model-based law there
    exp = taskilc.Experiment.preset("handwriting-word").with_params({"learning.trials": 1})
    with pytest.raises(taskilc.ExperimentError, match="contact.lift"):
        exp.run(law=lambda e, v, c: v)
    with pytest.raises(taskilc.ExperimentError, match="linear model"):
        exp.with_params({"learning.law": "norm-optimal"})

//! `Experiment.certify`: the convergence certificate of an experiment's learning as a
//! `taskilc.Certificate` (a dict of certificate.json's keys, the growth direction as numpy).

use crate::{convert, errors};
use pyo3::prelude::*;
use taskilc_experiment::{InputError, Loaded};

/// The certificate of `loaded` about `about` ("last", "desired" or a trial from 1), with
/// `predict` trials predicted and, if asked, the gain boundary and the mass-scale robustness;
/// refusals raised as ExperimentError, a trial that blows up as SimulationError.
pub fn certify<'py>(
    py: Python<'py>,
    loaded: &std::sync::Arc<Loaded>,
    about: Option<&Bound<'py, PyAny>>,
    predict: i64,
    boundary: bool,
    robustness: bool,
) -> PyResult<Bound<'py, PyAny>> {
    use taskilc::analysis::certificate::{About, CertifyError, CertifyOptions};
    let source = &loaded.source;
    let refuse = |path: &str, value: String, why: &str| {
        errors::input(py, &InputError::new(source, path, value, why))
    };
    let about = match about {
        None => About::Last,
        Some(a) if a.is_none() => About::Last,
        Some(a) => match (a.extract::<String>(), a.extract::<i64>()) {
            (Ok(s), _) if s == "last" => About::Last,
            (Ok(s), _) if s == "desired" => About::Desired,
            (_, Ok(n)) if n >= 1 => About::Trial(n as usize),
            _ => {
                return Err(refuse(
                    "about",
                    a.repr().map(|r| r.to_string()).unwrap_or_default(),
                    "must be \"last\", \"desired\" or a trial number from 1",
                ));
            }
        },
    };
    if predict < 0 {
        return Err(refuse("predict", predict.to_string(), "must be at least 0"));
    }
    let options = CertifyOptions {
        about,
        predict: predict as usize,
        boundary,
        robustness,
    };
    let loaded = loaded.clone();
    let result = py.detach(|| loaded.experiment.certify(&options));
    let c = result.map_err(|e| match e {
        CertifyError::Trial(sim) => errors::run(py, &loaded, &taskilc::RunError::Simulation(sim)),
        CertifyError::Invalid(core) => errors::argument(py, source, core),
        other => {
            let err = errors::ExperimentError::new_err(format!("{source}: {other}"));
            let v = err.value(py);
            let _ = v.setattr("file", source);
            let _ = v.setattr("reason", other.to_string());
            err
        }
    })?;
    let json =
        taskilc_report::certificate::certificate_json(&loaded.experiment, &loaded.metadata(), &c);
    let dict = convert::from_json(py, &json)?;
    let dict = py
        .import("taskilc._certificate")?
        .getattr("Certificate")?
        .call1((dict,))?;
    // the growth direction's signals as numpy arrays
    let numpy = py.import("numpy")?;
    let direction = dict.get_item("growth_direction")?;
    for key in direction.call_method0("keys")?.try_iter()? {
        let key = key?;
        let array = numpy.call_method1("asarray", (direction.get_item(&key)?, "float64"))?;
        direction.set_item(&key, array)?;
    }
    Ok(dict)
}

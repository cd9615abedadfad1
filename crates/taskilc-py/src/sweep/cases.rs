//! [`SweepCases`]: the cases of a sweep that came back, and what `taskilc sweep` makes of them
//! (results.csv, cases.json, results.parquet, the figures), byte for byte.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};
use taskilc_sweep::Sweep;
use taskilc_sweep::run::CaseResult;

/// The cases of a sweep that came back, sorted by case: the whole sweep (`complete`), or the
/// part an interrupted one finished. Writes and draws exactly what `taskilc sweep` does.
#[pyclass(module = "taskilc._native", frozen)]
pub struct SweepCases {
    sweep: Arc<Sweep>,
    /// The payload the sweep was rebuilt from (what a pickle holds).
    payload: String,
    cases: Vec<CaseResult>,
    complete: bool,
    /// The figures' stems, SVG texts and PNG bytes, drawn once when first asked for.
    figures: OnceLock<Result<Vec<Drawn>, String>>,
}

/// A figure drawn: its stem, its SVG text, its PNG bytes.
type Drawn = (String, String, Vec<u8>);

impl SweepCases {
    pub(super) fn new(
        sweep: Arc<Sweep>,
        payload: String,
        cases: Vec<CaseResult>,
        complete: bool,
    ) -> Self {
        Self {
            sweep,
            payload,
            cases,
            complete,
            figures: OnceLock::new(),
        }
    }

    pub(super) fn results_csv(&self) -> String {
        taskilc_sweep::shard::results_csv(&self.sweep, &self.cases)
    }

    fn cases_json_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        taskilc_sweep::shard::write_cases_json(&mut out, &self.sweep, &self.cases)
            .expect("writing to memory");
        out
    }

    /// The figures as `taskilc sweep` draws them, drawn into a temporary folder and read back.
    fn figures(&self, py: Python<'_>) -> PyResult<&[Drawn]> {
        // drawn once, the interpreter free meanwhile
        let drawn = py.detach(|| {
            self.figures.get_or_init(|| {
                let tmp = tempfile::tempdir().map_err(|e| format!("a temporary folder: {e}"))?;
                let dir = tmp.path();
                let stems = taskilc_report::sweep::write_figures(dir, &self.sweep, &self.cases)?;
                let read = |p: &Path| std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()));
                stems
                    .into_iter()
                    .map(|s| {
                        let svg = dir.join(format!("{s}.svg"));
                        let text = String::from_utf8(read(&svg)?)
                            .map_err(|e| format!("{}: {e}", svg.display()))?;
                        let png = read(&dir.join(format!("{s}.png")))?;
                        Ok((s, text, png))
                    })
                    .collect()
            })
        });
        drawn
            .as_deref()
            .map_err(|e| PyRuntimeError::new_err(e.clone()))
    }

    /// Figure `stem`, or a refusal naming those there are.
    fn figure(&self, py: Python<'_>, stem: &str) -> PyResult<&Drawn> {
        let figures = self.figures(py)?;
        figures.iter().find(|(s, _, _)| s == stem).ok_or_else(|| {
            let names: Vec<&str> = figures.iter().map(|(s, _, _)| s.as_str()).collect();
            PyValueError::new_err(format!(
                "figure {stem:?}: {} has {}",
                self.sweep.name,
                if names.is_empty() {
                    "no figures (its shape allows none)".to_string()
                } else {
                    names.join(", ")
                }
            ))
        })
    }

    fn count(&self, f: impl Fn(&CaseResult) -> bool) -> usize {
        self.cases.iter().filter(|c| f(c)).count()
    }
}

#[pymethods]
impl SweepCases {
    /// The sweep file's name (its path as given, or `<dict>`).
    #[getter]
    fn name(&self) -> &str {
        &self.sweep.name
    }

    /// The swept columns of the results table, in order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.sweep.columns()
    }

    /// Whether every case of the sweep is here (False for an interrupted sweep's part).
    #[getter]
    fn complete(&self) -> bool {
        self.complete
    }

    /// The numbers of the cases here, in order.
    fn ids(&self) -> Vec<usize> {
        self.cases.iter().map(|c| c.id).collect()
    }

    /// results.csv, as `taskilc sweep` writes it: one row per case and trial.
    #[pyo3(name = "results_csv")]
    fn py_results_csv(&self) -> String {
        self.results_csv()
    }

    /// results.parquet's bytes, as `taskilc sweep` writes them.
    fn results_parquet<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = taskilc_sweep::parquet_out::results_parquet(&self.sweep, &self.cases)
            .map_err(PyRuntimeError::new_err)?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// cases.json, as `taskilc sweep` writes it: each case's values, status and parameters.
    fn cases_json(&self) -> PyResult<String> {
        String::from_utf8(self.cases_json_bytes())
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The JSON line of each case (a shard file's lines), from which `_sweep_cases` rebuilds
    /// these cases.
    fn lines(&self) -> Vec<String> {
        self.cases.iter().map(|c| c.to_json().to_string()).collect()
    }

    /// Writes results.csv, cases.json, results.parquet and the figures (.png and .svg) into
    /// `folder`, the same bytes as `taskilc sweep --out folder`; the folder appears whole or
    /// not at all (an earlier output there is replaced; another folder is refused). Returns it.
    fn write(&self, py: Python<'_>, folder: PathBuf) -> PyResult<PathBuf> {
        let fail = PyRuntimeError::new_err;
        let staged = taskilc_output::StagedDir::new(&folder, "results.csv").map_err(fail)?;
        let parquet =
            taskilc_sweep::parquet_out::results_parquet(&self.sweep, &self.cases).map_err(fail)?;
        let dir = staged.path().to_path_buf();
        let files: [(&str, Vec<u8>); 3] = [
            ("results.csv", self.results_csv().into_bytes()),
            ("cases.json", self.cases_json_bytes()),
            ("results.parquet", parquet),
        ];
        py.detach(|| {
            for (name, bytes) in &files {
                let path = dir.join(name);
                std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
            }
            taskilc_report::sweep::write_figures(&dir, &self.sweep, &self.cases).map(|_| ())
        })
        .map_err(fail)?;
        staged.commit().map_err(fail)
    }

    /// The stems of the figures the sweep's shape allows ("map", "axis", "band",
    /// "histogram"), as `taskilc sweep` names its files.
    fn figure_names(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        Ok(self
            .figures(py)?
            .iter()
            .map(|(s, _, _)| s.clone())
            .collect())
    }

    /// The SVG text of figure `stem`, the bytes of `taskilc sweep`'s `stem.svg`.
    fn figure_svg(&self, py: Python<'_>, stem: &str) -> PyResult<String> {
        self.figure(py, stem).map(|(_, svg, _)| svg.clone())
    }

    /// The PNG bytes of figure `stem`, the bytes of `taskilc sweep`'s `stem.png`.
    fn figure_png<'py>(&self, py: Python<'py>, stem: &str) -> PyResult<Bound<'py, PyBytes>> {
        self.figure(py, stem)
            .map(|(_, _, png)| PyBytes::new(py, png))
    }

    /// What the cases did: `cases` (the sweep's), `done` (here), `ok`, `failed` (a trial
    /// stopped numerically), `invalid` (the experiment refused), `converged`.
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("cases", self.sweep.cases())?;
        d.set_item("done", self.cases.len())?;
        d.set_item("ok", self.count(|c| c.status == "ok"))?;
        d.set_item("failed", self.count(|c| c.status == "failed"))?;
        d.set_item("invalid", self.count(|c| c.status == "invalid"))?;
        d.set_item("converged", self.count(|c| c.converged == Some(true)))?;
        Ok(d)
    }

    fn __len__(&self) -> usize {
        self.cases.len()
    }

    fn __repr__(&self) -> String {
        let (n, total) = (self.cases.len(), self.sweep.cases());
        format!(
            "<taskilc.SweepCases {:?}: {}, {} converged, {} failed or refused>",
            self.sweep.name,
            if n == total {
                format!("{n} cases")
            } else {
                format!("{n} of {total} cases")
            },
            self.count(|c| c.converged == Some(true)),
            self.count(|c| c.status != "ok")
        )
    }

    /// Pickles as the payload and the lines (a worker or another process with the same files
    /// rebuilds it).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let rebuild = py.import("taskilc._native")?.getattr("_sweep_cases")?;
        let args = (self.payload.clone(), self.lines(), self.complete);
        PyTuple::new(py, [rebuild, args.into_pyobject(py)?.into_any()])
    }
}

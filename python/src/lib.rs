//! `monorail._monorail`: the Python extension module. A `Vehicle` is a
//! [`Session`] (a spec derived and compiled once); its methods are the
//! command line's analyses through the same library functions, returning
//! numpy arrays and the CLI's JSON documents as Python objects. The work of
//! each call runs with the interpreter lock released, so that threads can run
//! analyses concurrently. The pure-Python package `monorail` wraps it.

use monorail::analysis::{locus_analysis, modal_analysis, speed_grid};
use monorail::commands::simulate::{simulate_session, SimulateArgs};
use monorail::error::CommandError;
use monorail::report::output::{LinearOut, LocusOut, SimulationOut};
use monorail::session::Session;
use monorail::sweep::{self, Analyses, Cell, Plan, Point};
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString};
use std::path::PathBuf;

create_exception!(
    _monorail,
    MonorailError,
    PyException,
    "Any failure of a monorail analysis; the message is the command line's diagnostic."
);
create_exception!(
    _monorail,
    SpecError,
    MonorailError,
    "A spec that does not load, validate or derive (or a bad parameter): the message is the \
     command line's diagnostic, `file:line:col: message` with the source snippet; the \
     attributes `file`, `line`, `column` (None without a location), `message` and `help` \
     hold its parts."
);
create_exception!(
    _monorail,
    UsageError,
    MonorailError,
    "A bad argument (a speed of zero, a model number outside 1-4, a bad plan); `help` says how to fix it."
);
create_exception!(
    _monorail,
    SimulationError,
    MonorailError,
    "A simulation that failed (diverged, spent its step budget, ...)."
);

/// The Python exception of a command error, with the CLI's rendering.
fn to_py_err(e: CommandError) -> PyErr {
    let text = e.render(false).trim_end().to_string();
    Python::attach(|py| {
        let (err, help) = match &e {
            CommandError::Spec(s) => (SpecError::new_err(text), s.help().map(str::to_string)),
            CommandError::Usage { help, .. } => (UsageError::new_err(text), Some(help.clone())),
            CommandError::Simulation(_) => (SimulationError::new_err(text), None),
            _ => (MonorailError::new_err(text), None),
        };
        let value = err.value(py);
        let location = match &e {
            CommandError::Spec(s) => s.location(),
            _ => None,
        };
        let message = match &e {
            CommandError::Spec(s) => s.message().to_string(),
            CommandError::Usage { message, .. } => message.clone(),
            other => other.to_string(),
        };
        // Setting an attribute on a fresh exception cannot fail in practice;
        // the exception is raised either way.
        let _ = value.setattr("file", location.as_ref().map(|l| l.file.clone()));
        let _ = value.setattr("line", location.as_ref().map(|l| l.line));
        let _ = value.setattr("column", location.as_ref().map(|l| l.column));
        let _ = value.setattr("message", message);
        let _ = value.setattr("help", help);
        err
    })
}

/// A serde document as Python objects (dicts, lists, floats, ints, str, None).
fn to_python<'py, T: serde::Serialize + ?Sized>(
    py: Python<'py>,
    document: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let value = serde_json::to_value(document)
        .map_err(|e| MonorailError::new_err(format!("cannot convert the result: {e}")))?;
    json_to_python(py, &value)
}

fn json_to_python<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(x)) => x.into_pyobject(py)?.into_any(),
            (None, None) => f64::NAN.into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let items = items
                .iter()
                .map(|x| json_to_python(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(map) => {
            let d = PyDict::new(py);
            for (k, x) in map {
                d.set_item(k, json_to_python(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Row-major nested vectors as a 2-D numpy array.
fn matrix<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let n = rows.len();
    let m = rows.first().map_or(0, Vec::len);
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let a = Array2::from_shape_vec((n, m), flat)
        .map_err(|e| MonorailError::new_err(format!("ragged matrix: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// `NAME=VALUE` overrides of a dict, in its order.
fn overrides_of(set: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, f64)>> {
    let mut out = Vec::new();
    if let Some(d) = set {
        for (k, v) in d.iter() {
            out.push((k.extract::<String>()?, v.extract::<f64>()?));
        }
    }
    Ok(out)
}

fn as_strings(values: &[(String, f64)]) -> Vec<String> {
    values.iter().map(|(n, v)| format!("{n}={v:?}")).collect()
}

/// A vehicle spec, derived and compiled once, at a parameter set.
///
/// `Vehicle(spec="paper", set=None)`: `spec` is a path to a `.toml` spec
/// (any argument containing `/` or ending in `.toml`) or the name of an
/// embedded spec; `set` a dict of parameter overrides, like `--set`.
#[pyclass(module = "monorail._monorail")]
struct Vehicle {
    spec: String,
    overrides: Vec<(String, f64)>,
    session: Session,
}

#[pymethods]
impl Vehicle {
    #[new]
    #[pyo3(signature = (spec = "paper", set = None))]
    fn new(py: Python<'_>, spec: &str, set: Option<&Bound<'_, PyDict>>) -> PyResult<Vehicle> {
        let overrides = overrides_of(set)?;
        let strings = as_strings(&overrides);
        let session = py
            .detach(|| Session::open(Some(spec), &strings))
            .map_err(to_py_err)?;
        Ok(Vehicle {
            spec: spec.to_string(),
            overrides,
            session,
        })
    }

    /// The spec argument it was loaded from.
    #[getter]
    fn spec(&self) -> &str {
        &self.spec
    }

    /// The spec's name.
    #[getter]
    fn name(&self) -> &str {
        self.session.name()
    }

    /// The overrides applied so far, in order (what `--set` would repeat).
    #[getter]
    fn overrides<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.overrides {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Every parameter's current value, by name, in the compiled spec's order.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self
            .session
            .compiled
            .parameter_names()
            .iter()
            .zip(&self.session.params)
        {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// The declared parameters with their unit and meaning, as in the spec.
    #[getter]
    fn parameter_info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let s = &self.session;
        let items = s
            .derivation
            .spec
            .spec
            .parameters
            .iter()
            .map(|p| {
                let d = PyDict::new(py);
                let name = p.name.get_ref();
                d.set_item("name", name)?;
                d.set_item("value", s.compiled.index(name).map(|i| s.params[i]))?;
                d.set_item("unit", &p.unit)?;
                d.set_item("meaning", &p.meaning)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }

    /// The generalised coordinates (name, motion, axis, input).
    #[getter]
    fn coordinates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c: Vec<_> = self
            .session
            .coordinates()
            .iter()
            .map(monorail::report::output::CoordinateOut::of)
            .collect();
        to_python(py, &c)
    }

    /// The tyre names, in output order.
    #[getter]
    fn tyres(&self) -> Vec<String> {
        self.session.tyres()
    }

    /// Sets parameters (keyword arguments), as `--set NAME=VALUE` does: the
    /// spec's setter explains a name that is not a parameter, and the new
    /// parameter set is checked (finite, at equilibrium). Nothing changes
    /// when a value is refused.
    #[pyo3(signature = (**values))]
    fn set(&mut self, py: Python<'_>, values: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let values = overrides_of(values)?;
        let names: Vec<String> = values.iter().map(|(n, _)| n.clone()).collect();
        let base = &self.session;
        let session = py
            .detach(|| {
                sweep::check_parameter_names(base, &names)?;
                sweep::session_at(base, &Point(values.clone()))
            })
            .map_err(to_py_err)?;
        self.session = session;
        self.overrides.extend(values);
        Ok(())
    }

    /// Model 1 at `speed` (m/s): the `linear --json` document with the
    /// matrices as numpy arrays (`matrices`: M, C, K, Cnc, Cbar, K_input, A).
    fn linear<'py>(&self, py: Python<'py>, speed: f64) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.session;
        let (analysis, coordinates) = py
            .detach(|| Ok((modal_analysis(s, speed)?, s.coordinates())))
            .map_err(to_py_err)?;
        let doc = LinearOut::of(&analysis, &coordinates);
        let out = to_python(py, &doc)?;
        let m = &doc.matrices;
        let matrices = PyDict::new(py);
        for (name, rows) in [
            ("M", &m.M),
            ("C", &m.C),
            ("K", &m.K),
            ("Cnc", &m.Cnc),
            ("Cbar", &m.Cbar),
            ("K_input", &m.K_input),
            ("A", &m.A),
        ] {
            matrices.set_item(name, matrix(py, rows)?)?;
        }
        out.set_item("matrices", matrices)?;
        Ok(out)
    }

    /// Every mode's derivatives with respect to every parameter at `speed`
    /// (m/s): the `linear --sensitivities --json` document.
    fn sensitivities<'py>(&self, py: Python<'py>, speed: f64) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.session;
        let out = py
            .detach(|| {
                monorail::analysis::check_speed(speed)?;
                monorail::sensitivity::sensitivities(s, speed)
            })
            .map_err(to_py_err)?;
        to_python(py, &monorail::report::output::SensitivitiesOut::of(&out))
    }

    /// Model `model` (2-4) linearised by its exact Jacobian about its static
    /// equilibrium (`state = None`) or a state given by coordinate and rate
    /// names: the `linear --about --json` document, `state_matrix` a numpy
    /// array.
    #[pyo3(signature = (speed, model = 4, state = None))]
    fn linear_about<'py>(
        &self,
        py: Python<'py>,
        speed: f64,
        model: u8,
        state: Option<std::collections::BTreeMap<String, f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.session;
        let (analysis, coordinates) = py
            .detach(|| {
                monorail::analysis::check_speed(speed)?;
                let about = match &state {
                    None => monorail::about::About::Equilibrium,
                    Some(values) => monorail::about::About::of_values(values, s, "`state`")?,
                };
                Ok((
                    monorail::about::linearise(s, model, speed, &about)?,
                    s.coordinates(),
                ))
            })
            .map_err(to_py_err)?;
        let doc = monorail::report::output::AboutOut::of(&analysis, &coordinates);
        let out = to_python(py, &doc)?;
        out.set_item("state_matrix", matrix(py, &doc.state_matrix)?)?;
        Ok(out)
    }

    /// The root locus of model 1 from `start` to `stop` by `step` (m/s), with
    /// the `Vx -> inf` limit: the `locus --json` document.
    #[pyo3(signature = (start = 4.0, stop = 30.0, step = 0.5))]
    fn locus<'py>(
        &self,
        py: Python<'py>,
        start: f64,
        stop: f64,
        step: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.session;
        let doc = py
            .detach(|| {
                let speeds = speed_grid(start, stop, step)?;
                Ok(LocusOut::of(&locus_analysis(s, &speeds)?, &s.coordinates()))
            })
            .map_err(to_py_err)?;
        to_python(py, &doc)
    }

    /// One transient of model `model` (1-4) from rest at equilibrium, as
    /// `monorail simulate`: `time` (samples), `states` (samples x 2n, the
    /// rates then the coordinates, named by `state_names`), `outputs` by group
    /// (`tyres`: per tyre, `radial_force`, `lateral_force`,
    /// `cornering_stiffness`; `elements`: per force-element output,
    /// `deflection`, `rate`, `force`), and the `summary`, `lift_off`, `stats`,
    /// `input` of `simulate --json`.
    #[pyo3(signature = (model, input = "lateral-step", speed = 20.0, t_end = 2.0, *, output_step = None, rtol = None, atol = None, max_steps = None, max_samples = None, method = None))]
    #[allow(clippy::too_many_arguments)] // the command line's options, one per keyword
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        model: u8,
        input: &str,
        speed: f64,
        t_end: f64,
        output_step: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
        max_steps: Option<usize>,
        max_samples: Option<usize>,
        method: Option<&str>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = SimulateArgs::default();
        let args = SimulateArgs {
            model,
            input: input.to_string(),
            speed,
            t_end,
            output_step: output_step.unwrap_or(d.output_step),
            rtol: rtol.unwrap_or(d.rtol),
            atol: atol.unwrap_or(d.atol),
            max_steps: max_steps.unwrap_or(d.max_steps),
            max_samples: max_samples.unwrap_or(d.max_samples),
            method: match method {
                Some(m) => m.parse().map_err(UsageError::new_err)?,
                None => d.method,
            },
        };
        let s = &self.session;
        let r = py
            .detach(|| simulate_session(s, &args))
            .map_err(to_py_err)?;
        let doc = SimulationOut::of(&r, model, speed);
        let out = PyDict::new(py);
        for key in ["input", "lift_off", "model", "speed", "stats", "summary"] {
            let value = match key {
                "input" => to_python(py, &doc.input)?,
                "lift_off" => to_python(py, &doc.lift_off)?,
                "model" => to_python(py, &doc.model)?,
                "speed" => to_python(py, &doc.speed)?,
                "stats" => to_python(py, &doc.stats)?,
                _ => to_python(py, &doc.summary)?,
            };
            out.set_item(key, value)?;
        }
        out.set_item("time", r.times.clone().into_pyarray(py))?;
        out.set_item("states", matrix(py, &r.states)?)?;
        let coordinates: Vec<String> = r
            .description
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect();
        let mut state_names: Vec<String> = coordinates
            .iter()
            .map(|c| generator::vehicle::rate_name(c))
            .collect();
        state_names.extend(coordinates.iter().cloned());
        out.set_item("coordinates", coordinates)?;
        out.set_item("state_names", state_names)?;
        let tyres = PyDict::new(py);
        for (k, name) in r.description.tyres.iter().enumerate() {
            let series = |f: fn(&runtime::TyreOutput) -> f64| -> Vec<f64> {
                r.tyres
                    .iter()
                    .map(|sample| sample.get(k).map_or(f64::NAN, f))
                    .collect()
            };
            let t = PyDict::new(py);
            t.set_item("radial_force", series(|o| o.radial_force).into_pyarray(py))?;
            t.set_item(
                "lateral_force",
                series(|o| o.lateral_force).into_pyarray(py),
            )?;
            t.set_item(
                "cornering_stiffness",
                series(|o| o.cornering_stiffness).into_pyarray(py),
            )?;
            tyres.set_item(name, t)?;
        }
        let elements = PyDict::new(py);
        for (k, name) in r.description.elements.iter().enumerate() {
            let series = |f: fn(&runtime::ElementOutput) -> f64| -> Vec<f64> {
                r.elements
                    .iter()
                    .map(|sample| sample.get(k).map_or(f64::NAN, f))
                    .collect()
            };
            let e = PyDict::new(py);
            e.set_item("deflection", series(|o| o.deflection).into_pyarray(py))?;
            e.set_item("rate", series(|o| o.rate).into_pyarray(py))?;
            e.set_item("force", series(|o| o.force).into_pyarray(py))?;
            elements.set_item(name, e)?;
        }
        let outputs = PyDict::new(py);
        outputs.set_item("tyres", tyres)?;
        outputs.set_item("elements", elements)?;
        out.set_item("outputs", outputs)?;
        Ok(out.into_any())
    }

    /// The paper's section-5 study, written into `out` (report, figures,
    /// data) as `monorail study` writes it: `{report, summary, replaced}`.
    fn study<'py>(&self, py: Python<'py>, out: PathBuf) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.session;
        let outcome = py
            .detach(|| {
                let data = monorail::study::compute(s, &monorail::study::StudyOptions::default())?;
                monorail::study::report::write(&data, &out)
            })
            .map_err(to_py_err)?;
        let d = PyDict::new(py);
        d.set_item("report", outcome.report)?;
        d.set_item("summary", outcome.summary)?;
        d.set_item("replaced", outcome.replaced)?;
        Ok(d)
    }

    /// Writes the generated Rust module of the spec (with the overrides as
    /// its values) into `out`, as `monorail generate SPEC --out` does (a file
    /// it did not write is never overwritten): the paths written.
    fn generate(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        let strings = as_strings(&self.overrides);
        let spec = self.spec.clone();
        py.detach(|| {
            let loaded = monorail::spec_arg::load(Some(&spec), &strings)?;
            let modules = generator::builder::Builder::new()
                .module_files(true)
                .regenerate_command(monorail::commands::generate::REGENERATE)
                .loaded_spec(loaded)
                .generate()
                .map_err(build_error)?;
            let outcomes =
                generator::builder::write_modules(&modules, &out, false).map_err(build_error)?;
            Ok(outcomes.into_iter().map(|(p, _)| p).collect())
        })
        .map_err(to_py_err)
    }

    /// Runs a plan file (`.toml` or `.csv`, see docs/sweep.md) on `jobs`
    /// threads (None: every core): one dict per point, in plan order.
    #[pyo3(signature = (plan, jobs = None))]
    fn sweep<'py>(
        &self,
        py: Python<'py>,
        plan: PathBuf,
        jobs: Option<usize>,
    ) -> PyResult<Bound<'py, PyList>> {
        let plan = sweep::read_plan(&plan).map_err(to_py_err)?;
        self.run_plan(py, &plan, jobs, 1)
    }

    /// Runs `points` (a list of dicts of parameter values, every one setting
    /// the same names) with a simulation (`simulate`: a dict of `model`,
    /// `input`, `t_end`, `output_step`, `rtol`, `atol`) and/or the linear
    /// analysis; rows numbered from `first`. The building block of a
    /// distributed sweep (`monorail.distributed`).
    #[pyo3(signature = (points, simulate = None, linear = false, jobs = None, first = 1))]
    fn sweep_points<'py>(
        &self,
        py: Python<'py>,
        points: Vec<Bound<'py, PyDict>>,
        simulate: Option<&Bound<'py, PyDict>>,
        linear: bool,
        jobs: Option<usize>,
        first: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        let mut parameters: Vec<String> = Vec::new();
        let mut list = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            let values = overrides_of(Some(p))?;
            let names: Vec<String> = values.iter().map(|(n, _)| n.clone()).collect();
            if i == 0 {
                parameters = names;
            } else if names != parameters {
                return Err(UsageError::new_err(format!(
                    "point {} sets {:?}, the first point {:?}: every point sets the same parameters in the same order",
                    i + 1,
                    names,
                    parameters
                )));
            }
            list.push(Point(values));
        }
        let simulate = match simulate {
            None => None,
            Some(d) => {
                let mut args = SimulateArgs::default();
                for (k, v) in d.iter() {
                    let key: String = k.extract()?;
                    match key.as_str() {
                        "model" => args.model = v.extract()?,
                        "input" => args.input = v.extract()?,
                        "t_end" => args.t_end = v.extract()?,
                        "output_step" => args.output_step = v.extract()?,
                        "rtol" => args.rtol = v.extract()?,
                        "atol" => args.atol = v.extract()?,
                        "method" => {
                            let m: String = v.extract()?;
                            args.method = m.parse().map_err(UsageError::new_err)?;
                        }
                        other => {
                            return Err(UsageError::new_err(format!(
                                "unknown simulation setting `{other}` (model, input, t_end, output_step, rtol, atol, method)"
                            )))
                        }
                    }
                }
                Some(args)
            }
        };
        let plan = Plan {
            parameters,
            points: list,
            analyses: Analyses { simulate, linear },
        };
        self.run_plan(py, &plan, jobs, first)
    }

    /// The fastest of `repeats` runs of the simulation `simulate` makes,
    /// timed inside Rust (seconds): the baseline of the Python call's
    /// overhead in `python/bench/overhead.py`, measured in the same process.
    #[pyo3(signature = (repeats, model = 4, input = "lateral-step", speed = 20.0, t_end = 2.0))]
    fn _time_simulate(
        &self,
        py: Python<'_>,
        repeats: usize,
        model: u8,
        input: &str,
        speed: f64,
        t_end: f64,
    ) -> PyResult<f64> {
        let args = SimulateArgs {
            model,
            input: input.to_string(),
            speed,
            t_end,
            ..SimulateArgs::default()
        };
        let s = &self.session;
        py.detach(|| {
            let mut best = f64::INFINITY;
            for _ in 0..repeats.max(1) {
                let start = std::time::Instant::now();
                let r = simulate_session(s, &args)?;
                best = best.min(start.elapsed().as_secs_f64());
                std::hint::black_box(r);
            }
            Ok(best)
        })
        .map_err(to_py_err)
    }

    /// Pickled as its spec argument and overrides (a worker process derives
    /// it again).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.borrow();
        let set = this.overrides(py)?;
        let cls = slf.get_type();
        (cls, (this.spec.clone(), set))
            .into_pyobject(py)
            .map(Bound::into_any)
    }

    fn __repr__(&self) -> String {
        format!("Vehicle({:?}, set={:?})", self.spec, self.overrides)
    }
}

impl Vehicle {
    fn run_plan<'py>(
        &self,
        py: Python<'py>,
        plan: &Plan,
        jobs: Option<usize>,
        first: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        if jobs == Some(0) {
            return Err(UsageError::new_err(
                "jobs must be at least 1 (or None for every core)",
            ));
        }
        let s = &self.session;
        let rows = py.detach(|| sweep::run(s, plan, jobs)).map_err(to_py_err)?;
        let columns = sweep::summary_columns(s, &plan.analyses);
        let items = rows
            .iter()
            .map(|row| {
                let d = PyDict::new(py);
                d.set_item("point", row.point + first - 1)?;
                for (name, value) in &row.values.0 {
                    d.set_item(name, value)?;
                }
                for (name, cell) in columns.iter().zip(&row.cells) {
                    match cell {
                        Cell::Number(x) if x.is_finite() => d.set_item(name, x)?,
                        Cell::Count(n) => d.set_item(name, n)?,
                        Cell::Text(t) => d.set_item(name, t)?,
                        _ => d.set_item(name, py.None())?,
                    }
                }
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, items)
    }
}

/// A builder failure, keeping a spec's own diagnostic.
fn build_error(e: generator::builder::BuildError) -> CommandError {
    match e {
        generator::builder::BuildError::Spec { error, .. } => CommandError::Spec(error),
        generator::builder::BuildError::Emit { error, .. } => CommandError::Emit(error),
        other => CommandError::Build(Box::new(other)),
    }
}

/// A plan file read as the sweep reads it: `{parameters, points (dicts),
/// simulate (dict or None), linear}`, so that a distributed engine can split
/// its points.
#[pyfunction]
fn read_plan<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let plan = sweep::read_plan(&path).map_err(to_py_err)?;
    let d = PyDict::new(py);
    d.set_item("parameters", &plan.parameters)?;
    let points = plan
        .points
        .iter()
        .map(|p| {
            let point = PyDict::new(py);
            for (k, v) in &p.0 {
                point.set_item(k, v)?;
            }
            Ok(point)
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("points", points)?;
    match &plan.analyses.simulate {
        Some(a) => {
            let s = PyDict::new(py);
            s.set_item("model", a.model)?;
            s.set_item("input", &a.input)?;
            s.set_item("t_end", a.t_end)?;
            s.set_item("output_step", a.output_step)?;
            s.set_item("rtol", a.rtol)?;
            s.set_item("atol", a.atol)?;
            d.set_item("simulate", s)?;
        }
        None => d.set_item("simulate", py.None())?,
    }
    d.set_item("linear", plan.analyses.linear)?;
    Ok(d)
}

/// The names of the embedded specs.
#[pyfunction]
fn embedded_specs() -> Vec<&'static str> {
    model_spec::EMBEDDED_SPECS.iter().map(|(n, _)| *n).collect()
}

#[pymodule]
fn _monorail(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Vehicle>()?;
    m.add_function(wrap_pyfunction!(embedded_specs, m)?)?;
    m.add_function(wrap_pyfunction!(read_plan, m)?)?;
    m.add("MonorailError", py.get_type::<MonorailError>())?;
    m.add("SpecError", py.get_type::<SpecError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

//! drillsim's Python module (`drillsim._drillsim`): the library's scenario,
//! run and sweep as Python calls, the samples as NumPy arrays handed over
//! without a copy. The pure-Python package `drillsim` (../drillsim/) wraps
//! it in typed classes; docs/python.md is the user's page.
//!
//! Every long call runs the library on a worker thread with the GIL
//! released; the calling thread waits in slices of [`POLL`], taking the GIL
//! between them to run Python's signal handlers. A KeyboardInterrupt there
//! becomes the library's stop request ([`drillsim::interrupt::request`]),
//! which ends the run as SIGINT ends `drillsim run` (every sink finished,
//! the outputs whole); the call then raises the KeyboardInterrupt with the
//! partial result attached, and the request is withdrawn.

use drillsim::record::{Outcome, Sample, Sink, Tee};
use drillsim::run as dsrun;
use drillsim::scenario::{Scenario, ScenarioError as LibScenarioError};
use drillsim::sink::rerun::target::RerunTarget;
use drillsim::sink::rerun::Recording;
use numpy::IntoPyArray;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::{Path, PathBuf};
use std::time::Duration;

pyo3::create_exception!(
    drillsim,
    ScenarioError,
    PyValueError,
    "A scenario (file, text or replaced key) broke a rule: the message is the TOML's own; \
     the attributes file, key, value, rule and line say where and what."
);

/// How long the waiting thread sleeps (GIL released) between two looks at
/// Python's signals.
const POLL: Duration = Duration::from_millis(20);

/// A library scenario error as a Python `ScenarioError` with its fields.
fn scenario_err(py: Python<'_>, e: &LibScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let v = err.value(py);
    let _ = v.setattr("file", &e.file);
    let _ = v.setattr("key", &e.key);
    let _ = v.setattr("value", &e.value);
    let _ = v.setattr("rule", &e.rule);
    let _ = v.setattr("line", e.line);
    err
}

/// A `ScenarioError` of a call's own argument (no file).
fn argument_err(py: Python<'_>, key: &str, value: &str, rule: &str) -> PyErr {
    scenario_err(
        py,
        &LibScenarioError {
            file: "<python>".into(),
            key: key.into(),
            value: value.into(),
            rule: rule.into(),
            line: None,
        },
    )
}

/// Runs `work` on a worker thread with the GIL released, looking at
/// Python's signals every [`POLL`]. Returns its value and the
/// KeyboardInterrupt (or other error of a signal handler) that stopped it,
/// if one did: then the library's stop request was made. A stop request
/// seen when `work` returns (a signal's, or [`request_stop`]'s from another
/// thread) is withdrawn, so the next call runs to its end. A panic of
/// `work` is resumed here (PyO3 raises it as a PanicException).
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> (T, Option<PyErr>) {
    use std::sync::mpsc::RecvTimeoutError;
    let mut signal: Option<PyErr> = None;
    let value = std::thread::scope(|s| {
        let (tx, rx) = std::sync::mpsc::channel();
        let worker = s.spawn(move || {
            let _ = tx.send(work());
        });
        let mut rx = rx;
        loop {
            // The receiver is Send but not Sync: moved into the released
            // section and back.
            let (got, back) = py.detach(move || (rx.recv_timeout(POLL), rx));
            rx = back;
            match got {
                Ok(v) => break v,
                Err(RecvTimeoutError::Timeout) => {
                    if signal.is_none() {
                        if let Err(e) = py.check_signals() {
                            drillsim::interrupt::request();
                            signal = Some(e);
                        }
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    // The worker ended without a value: it panicked.
                    match py.detach(|| worker.join()) {
                        Err(panic) => std::panic::resume_unwind(panic),
                        Ok(()) => unreachable!("the worker sends before it ends"),
                    }
                }
            }
        }
    });
    if signal.is_some() || drillsim::interrupt::requested() {
        drillsim::interrupt::clear();
    }
    (value, signal)
}

/// [`interruptible`] for calls that do not poll the stop request (reading
/// a scenario, identifying a ROM): they finish, then a KeyboardInterrupt
/// that came meanwhile is raised.
fn uninterrupted<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let (v, signal) = interruptible(py, work);
    match signal {
        Some(e) => Err(e),
        None => Ok(v),
    }
}

/// A scenario, validated (the library's [`Scenario`]: parsed, its rig read,
/// every check passed).
#[pyclass(frozen, module = "drillsim._drillsim", name = "Scenario")]
#[derive(Clone)]
struct PyScenario {
    sc: Scenario,
}

fn to_toml(py: Python<'_>, key: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(v.extract()?))
    } else if v.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(v.extract().map_err(|_| {
            argument_err(py, key, &v.to_string(), "an integer beyond 64 bits")
        })?))
    } else if v.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(v.extract()?))
    } else if v.is_instance_of::<PyString>() {
        Ok(toml::Value::String(v.extract()?))
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for x in v.try_iter()? {
            out.push(to_toml(py, key, &x?)?);
        }
        Ok(toml::Value::Array(out))
    } else if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract()?;
            t.insert(k.clone(), to_toml(py, &format!("{key}.{k}"), &x)?);
        }
        Ok(toml::Value::Table(t))
    } else if let Ok(x) = v.extract::<f64>() {
        // NumPy scalars and anything else with __float__.
        Ok(toml::Value::Float(x))
    } else {
        Err(argument_err(
            py,
            key,
            &v.repr().map(|r| r.to_string()).unwrap_or_default(),
            "a value of TOML's kinds: bool, int, float, str, list or dict (None removes the key)",
        ))
    }
}

/// Sets (or, for `None`, removes) the dotted `key` in the document.
fn set_key(
    py: Python<'_>,
    doc: &mut toml::Table,
    key: &str,
    value: Option<toml::Value>,
) -> PyResult<()> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(argument_err(
            py,
            key,
            "",
            "a key is a dotted path of names (duration, drive.speed_rpm, rig.m_b)",
        ));
    }
    let (leaf, tables) = parts.split_last().expect("split gives one part at least");
    let mut t = doc;
    for (i, p) in tables.iter().enumerate() {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = match entry {
            toml::Value::Table(inner) => inner,
            _ => {
                return Err(argument_err(
                    py,
                    key,
                    "",
                    &format!("`{}` is not a table", parts[..=i].join(".")),
                ))
            }
        };
    }
    match value {
        Some(v) => {
            t.insert(leaf.to_string(), v);
        }
        None => {
            t.remove(*leaf);
        }
    }
    Ok(())
}

#[pymethods]
impl PyScenario {
    /// Reads, parses and prepares a scenario file (as `drillsim run FILE`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let r = uninterrupted(py, || dsrun::load(&path))?;
        r.map(|sc| PyScenario { sc })
            .map_err(|e| scenario_err(py, &e))
    }

    /// Parses and prepares scenario text; `name` is the default name (the
    /// text's `name` key wins), `file` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (text, name = "python", file = "<string>"))]
    fn from_text(py: Python<'_>, text: &str, name: &str, file: &str) -> PyResult<Self> {
        let r = uninterrupted(py, || dsrun::load_text(text, file, name))?;
        r.map(|sc| PyScenario { sc })
            .map_err(|e| scenario_err(py, &e))
    }

    /// The embedded default scenario (`drillsim run` without a file).
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Self> {
        let sc = uninterrupted(py, dsrun::default_scenario)?;
        Ok(PyScenario { sc })
    }

    /// The embedded reduced-order default scenario.
    #[staticmethod]
    fn rom_default(py: Python<'_>) -> PyResult<Self> {
        let sc = uninterrupted(py, dsrun::rom_default_scenario)?;
        Ok(PyScenario { sc })
    }

    /// The scenario with keys set as if written in its TOML (dotted keys in
    /// `values`; in keyword arguments `__` stands for the dot), `None`
    /// removing a key; parsed and checked again as a file is.
    #[pyo3(signature = (values = None, **kwargs))]
    fn replace(
        &self,
        py: Python<'_>,
        values: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut doc: toml::Table = self.sc.text.parse().map_err(|e: toml::de::Error| {
            argument_err(
                py,
                "",
                "",
                &format!("the scenario's text does not parse: {e}"),
            )
        })?;
        let mut edits: Vec<(String, Bound<'_, PyAny>)> = Vec::new();
        for d in values.into_iter() {
            for (k, v) in d.iter() {
                edits.push((k.extract()?, v));
            }
        }
        for d in kwargs.into_iter() {
            for (k, v) in d.iter() {
                let k: String = k.extract()?;
                edits.push((k.replace("__", "."), v));
            }
        }
        for (k, v) in &edits {
            let val = if v.is_none() {
                None
            } else {
                Some(to_toml(py, k, v)?)
            };
            set_key(py, &mut doc, k, val)?;
        }
        let text = toml::to_string(&doc)
            .map_err(|e| argument_err(py, "", "", &format!("cannot write the TOML: {e}")))?;
        let (source, stem) = (self.sc.source.clone(), self.sc.name.clone());
        let r = uninterrupted(py, || {
            drillsim::scenario::parse(&text, &source, &stem).and_then(dsrun::prepare)
        })?;
        // The rewritten text's line numbers are nobody's: the error names
        // the scenario's source, the key, the value and the rule.
        r.map(|sc| PyScenario { sc }).map_err(|mut e| {
            e.line = None;
            scenario_err(py, &e)
        })
    }

    /// The same as [`PyScenario::replace`] (the issue's `with_` spelling).
    #[pyo3(signature = (values = None, **kwargs))]
    fn with_(
        &self,
        py: Python<'_>,
        values: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        self.replace(py, values, kwargs)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.sc.name
    }

    /// Where it came from (a path, `<string>`, `<embedded default>`).
    #[getter]
    fn source(&self) -> &str {
        &self.sc.source
    }

    /// The scenario's TOML text.
    #[getter]
    fn text(&self) -> &str {
        &self.sc.text
    }

    /// The model's name (`rapier`, `rom.liao3`, ...).
    #[getter]
    fn model(&self) -> &'static str {
        self.sc.model.name()
    }

    /// Simulated time [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.sc.duration
    }

    /// Samples per second.
    #[getter]
    fn sample_rate(&self) -> f64 {
        self.sc.sample_rate
    }

    /// The FNV-1a hash of the text (as in summary.json).
    #[getter]
    fn hash(&self) -> String {
        self.sc.hash()
    }

    /// Whether the scenario has a `[sweep]` table.
    #[getter]
    fn has_sweep(&self) -> bool {
        self.sc.sweep.is_some()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, model={:?}, duration={}, source={:?})",
            self.sc.name,
            self.sc.model.name(),
            self.sc.duration,
            self.sc.source
        )
    }
}

/// The float columns of [`Sample::COLUMNS`] (all but `state`), each a
/// `Vec` that NumPy takes over.
struct Columns {
    float: Vec<Vec<f64>>,
    state: Vec<u8>,
}

const STATE: usize = 18;

impl Columns {
    fn new(sc: &Scenario) -> Self {
        // The schedule's sample count, reserved (bounded: a wrong guess only
        // costs a reallocation).
        let n = (sc.duration * sc.sample_rate).ceil();
        let n = if n.is_finite() && n >= 0.0 {
            (n as usize).saturating_add(2).min(1 << 22)
        } else {
            0
        };
        Columns {
            float: (0..Sample::COLUMNS.len() - 1)
                .map(|_| Vec::with_capacity(n))
                .collect(),
            state: Vec::with_capacity(n),
        }
    }
}

impl Sink for Columns {
    fn sample(&mut self, s: &Sample) -> std::io::Result<()> {
        let v = s.values();
        let mut k = 0;
        for (i, x) in v.iter().enumerate() {
            if i == STATE {
                continue;
            }
            self.float[k].push(*x);
            k += 1;
        }
        self.state.push(s.state.code());
        Ok(())
    }

    fn finish(&mut self, _outcome: &Outcome) -> std::io::Result<()> {
        Ok(())
    }
}

/// What a run hands back to Python.
struct RunOutput {
    columns: Columns,
    summary: String,
    warnings: Vec<String>,
}

fn io_err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The recording a run asks for: `rerun` (the CLI's `--rerun` syntax), else
/// the scenario's `[output] rerun`; a file without a name is
/// `recording.rrd` in `out` (or the working folder).
fn open_recording(
    sc: &Scenario,
    rerun: Option<&RerunTarget>,
    out: Option<&Path>,
) -> Result<Option<(Recording, Option<String>)>, String> {
    let target = match rerun.or(sc.rerun.as_ref()) {
        None | Some(RerunTarget::Off) => return Ok(None),
        Some(t) => t,
    };
    let folder = out.map(Path::to_path_buf).unwrap_or_default();
    let default_file = folder.join(drillsim::sink::rerun::target::DEFAULT_FILE);
    // A scenario's own file name is relative to the run's folder, as for
    // `drillsim run`; the argument's to the working folder.
    let base = if rerun.is_some() { None } else { out };
    let Some(dest) = target.destination(&default_file, base) else {
        return Ok(None);
    };
    let labels = [sc.name.clone()];
    Recording::open(&dest, &default_file, &labels, &sc.name)
        .map(Some)
        .map_err(|e| e.to_string())
}

fn run_job(
    sc: &Scenario,
    out: Option<&Path>,
    rerun: Option<&RerunTarget>,
) -> Result<RunOutput, String> {
    let mut warnings = Vec::new();
    let mut columns = Columns::new(sc);
    if let Some(dir) = out {
        use drillsim::sink::guard;
        guard::check_folder(dir, &guard::RUN_FILES).map_err(io_err)?;
        // Before the recording opens: a live one's fall-back file is in it.
        guard::create_folder(dir).map_err(io_err)?;
    }
    let recording = open_recording(sc, rerun, out)?;
    let mut rec_sink = match &recording {
        Some((rec, note)) => {
            if let Some(n) = note {
                warnings.push(n.clone());
            }
            Some(rec.sink(0, &sc.info(), sc.frame_rate).map_err(io_err)?)
        }
        None => None,
    };
    let summary = match out {
        Some(dir) => {
            let lock = drillsim::sink::guard::lock_all(&[dir]).map_err(io_err)?;
            let result = {
                let mut tee = Tee::new();
                tee.push(&mut columns);
                if let Some(r) = rec_sink.as_mut() {
                    tee.push(r);
                }
                dsrun::run_to_dir(sc, dir, Some(&mut tee)).map_err(io_err)
            };
            drop(lock);
            result?;
            let path = dir.join("summary.json");
            let json = std::fs::read_to_string(&path)
                .map_err(|e| format!("reading back {}: {e}", path.display()))?;
            json
        }
        None => {
            let mut acc = dsrun::summary_accumulator(sc);
            let report = {
                let mut tee = Tee::new();
                tee.push(&mut columns);
                tee.push(&mut acc);
                if let Some(r) = rec_sink.as_mut() {
                    tee.push(r);
                }
                dsrun::run_into(sc, &mut tee).map_err(io_err)?
            };
            let json = dsrun::summary_json(sc, &report, acc.statistics()).map_err(io_err)?;
            if let Some(r) = rec_sink.as_mut() {
                r.summary(&json).map_err(io_err)?;
            }
            json
        }
    };
    drop(rec_sink);
    if let Some((rec, _)) = recording {
        if let Some(w) = rec.close().map_err(io_err)? {
            warnings.push(w);
        }
    }
    Ok(RunOutput {
        columns,
        summary,
        warnings,
    })
}

/// The `rerun=` argument: the CLI's `--rerun` words (`save=FILE`,
/// `connect=URL`, ...), with `save:FILE` and `connect:URL` read as those.
fn parse_rerun(py: Python<'_>, rerun: Option<&str>) -> PyResult<Option<RerunTarget>> {
    rerun
        .map(|s| {
            let cli = ["save", "connect"]
                .iter()
                .find_map(|m| {
                    s.strip_prefix(m)?
                        .strip_prefix(':')
                        .map(|a| format!("{m}={a}"))
                })
                .unwrap_or_else(|| s.to_string());
            cli.parse::<RerunTarget>()
                .map_err(|e| argument_err(py, "rerun", s, &e))
        })
        .transpose()
}

/// Runs a scenario: `(columns, summary_json, warnings)`, or raises
/// KeyboardInterrupt with `.partial` = the same triple of the run up to the
/// stop.
#[pyfunction]
#[pyo3(signature = (scenario, *, out = None, rerun = None))]
fn run<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    out: Option<PathBuf>,
    rerun: Option<&str>,
) -> PyResult<Bound<'py, PyTuple>> {
    let target = parse_rerun(py, rerun)?;
    let sc = &scenario.sc;
    let (result, signal) = interruptible(py, || run_job(sc, out.as_deref(), target.as_ref()));
    let output = result.map_err(PyOSError::new_err)?;
    let tuple = run_tuple(py, output)?;
    // A Ctrl-C that came as the run ended raises too (with the whole run).
    if let Some(e) = signal {
        let _ = e.value(py).setattr("partial", &tuple);
        return Err(e);
    }
    Ok(tuple)
}

fn run_tuple<'py>(py: Python<'py>, output: RunOutput) -> PyResult<Bound<'py, PyTuple>> {
    let cols = PyDict::new(py);
    let mut floats = output.columns.float.into_iter();
    let mut state = Some(output.columns.state);
    for (i, name) in Sample::COLUMNS.iter().enumerate() {
        if i == STATE {
            let v = state.take().unwrap_or_default();
            cols.set_item(*name, v.into_pyarray(py))?;
        } else {
            let v = floats.next().unwrap_or_default();
            cols.set_item(*name, v.into_pyarray(py))?;
        }
    }
    PyTuple::new(
        py,
        [
            cols.into_any(),
            PyString::new(py, &output.summary).into_any(),
            PyList::new(py, output.warnings)?.into_any(),
        ],
    )
}

/// The scenario with its `[sweep]` table replaced by `table` (when given).
fn with_sweep_table(
    py: Python<'_>,
    sc: &Scenario,
    table: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let Some(table) = table else {
        if sc.sweep.is_none() {
            return Err(argument_err(
                py,
                "sweep",
                "",
                "the scenario has no [sweep] table: give grid={KEY: values, ...}",
            ));
        }
        return Ok(sc.clone());
    };
    let mut doc: toml::Table = sc.text.parse().map_err(|e: toml::de::Error| {
        argument_err(
            py,
            "",
            "",
            &format!("the scenario's text does not parse: {e}"),
        )
    })?;
    doc.remove("sweep");
    for (k, v) in table.iter() {
        let k: String = k.extract()?;
        let key = format!("sweep.{k}");
        set_key(py, &mut doc, &key, Some(to_toml(py, &key, &v)?))?;
    }
    let text = toml::to_string(&doc)
        .map_err(|e| argument_err(py, "sweep", "", &format!("cannot write the TOML: {e}")))?;
    let (source, stem) = (sc.source.clone(), sc.name.clone());
    let r = uninterrupted(py, || {
        drillsim::scenario::parse(&text, &source, &stem).and_then(dsrun::prepare)
    })?;
    r.map_err(|e| scenario_err(py, &e))
}

enum SweepFail {
    Input(LibScenarioError),
    Other(String),
}

/// The sweep's `runs.csv` text and its report (JSON), in memory or, with
/// `out`, through the resumable sweep folder of `drillsim sweep`.
fn sweep_job(
    sc: &Scenario,
    threads: usize,
    out: Option<&Path>,
    allow_large: bool,
) -> Result<(String, String), SweepFail> {
    use drillsim::sweep::{self, budget, grid, outputs};
    let threads = if threads == 0 {
        sweep::limits::max_threads()
    } else {
        threads.min(sweep::limits::max_threads())
    };
    match out {
        Some(dir) => {
            let opts = sweep::Options {
                out: dir.to_path_buf(),
                threads,
                shard: grid::Shard::parse("1/1").map_err(SweepFail::Other)?,
                progress: drillsim::progress::Mode::Off,
            };
            let report = sweep::sweep_large(sc, &opts, allow_large).map_err(|e| match e {
                sweep::SweepError::Input(e) => SweepFail::Input(e),
                e => SweepFail::Other(e.to_string()),
            })?;
            let json =
                serde_json::to_string(&report).map_err(|e| SweepFail::Other(e.to_string()))?;
            let runs = if report.complete {
                std::fs::read_to_string(dir.join("runs.csv"))
                    .map_err(|e| SweepFail::Other(e.to_string()))?
            } else {
                String::new()
            };
            Ok((runs, json))
        }
        None => {
            let start = std::time::Instant::now();
            let grid = grid::expand(sc).map_err(SweepFail::Input)?;
            if !allow_large {
                if let Some(g) = budget::estimate_grid(&grid) {
                    budget::check_grid(sc, &grid, &g).map_err(SweepFail::Input)?;
                }
            }
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| SweepFail::Other(format!("cannot start the thread pool: {e}")))?;
            let results = pool.install(|| sweep::run_in_memory(&grid));
            let interrupted = drillsim::interrupt::requested();
            let count = |s: sweep::Status| results.iter().filter(|r| r.status == s).count();
            let json = serde_json::json!({
                "points": grid.points.len(),
                "ran": results.len(),
                "skipped": 0,
                "completed": count(sweep::Status::Completed),
                "diverged": count(sweep::Status::Diverged),
                "failed": count(sweep::Status::Failed),
                "wall_time": start.elapsed().as_secs_f64(),
                "complete": !interrupted,
                "interrupted": interrupted,
            });
            Ok((outputs::runs_csv(sc, &grid, &results), json.to_string()))
        }
    }
}

/// Runs a sweep (the scenario's `[sweep]` table, or `grid` in its place)
/// with the GIL released: `(runs_csv_text, report_json)`.
#[pyfunction]
#[pyo3(signature = (scenario, grid = None, *, threads = 0, out = None, allow_large = false))]
fn sweep<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    grid: Option<&Bound<'py, PyDict>>,
    threads: usize,
    out: Option<PathBuf>,
    allow_large: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let sc = with_sweep_table(py, &scenario.sc, grid)?;
    let (result, signal) =
        interruptible(py, || sweep_job(&sc, threads, out.as_deref(), allow_large));
    let (runs, json) = result.map_err(|e| match e {
        SweepFail::Input(e) => scenario_err(py, &e),
        SweepFail::Other(m) => PyRuntimeError::new_err(m),
    })?;
    let tuple = PyTuple::new(py, [runs, json])?;
    if let Some(e) = signal {
        let _ = e.value(py).setattr("partial", &tuple);
        return Err(e);
    }
    Ok(tuple)
}

/// A `ScenarioError` of a message the library gives as text (a rig file,
/// a URDF, a calibration spec, a continuation request): `rule` is the
/// message, `file` the input.
fn input_err(py: Python<'_>, file: &str, msg: impl std::fmt::Display) -> PyErr {
    scenario_err(
        py,
        &LibScenarioError {
            file: file.into(),
            key: String::new(),
            value: String::new(),
            rule: msg.to_string(),
            line: None,
        },
    )
}

/// `drillsim model [RIG]`: the URDF of a rig file (the lab rig without
/// one), or with `provenance` its table of where each value comes from.
#[pyfunction]
#[pyo3(signature = (rig = None, *, provenance = false))]
fn model(py: Python<'_>, rig: Option<PathBuf>, provenance: bool) -> PyResult<String> {
    use drillsim::rig;
    let file = rig
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "<lab rig>".into());
    let r = uninterrupted(py, || {
        let rig = match &rig {
            None => rig::Rig::lab(),
            Some(path) => rig::load(path)?,
        };
        Ok::<_, String>(if provenance {
            rig::provenance::table(&rig)
        } else {
            rig::urdf::write(&rig)
        })
    })?;
    r.map_err(|e| input_err(py, &file, e))
}

/// `drillsim reduce URDF`: identifies a ROM of the URDF rig (static tests on
/// the multibody, a few seconds); `(scenario_text, table)`.
#[pyfunction]
#[pyo3(signature = (urdf, *, model = "rom.exact3", speed_rpm = 73.8, pair = "rubber-aluminium"))]
fn reduce(
    py: Python<'_>,
    urdf: PathBuf,
    model: &str,
    speed_rpm: f64,
    pair: &str,
) -> PyResult<(String, String)> {
    use drillsim::scenario::{check, drive};
    let file = urdf.display().to_string();
    if !matches!(model, "rom.exact3" | "rom.liao3") {
        return Err(argument_err(
            py,
            "model",
            model,
            "one of rom.exact3, rom.liao3",
        ));
    }
    check::option("speed_rpm", "drive.speed_rpm", speed_rpm, drive::SPEED_RULE)
        .map_err(|e| argument_err(py, "speed_rpm", &speed_rpm.to_string(), &e))?;
    if drillsim::model::contact::friction_pair(pair).is_none() {
        return Err(argument_err(
            py,
            "pair",
            pair,
            "unknown friction pair (aluminium-aluminium, rubber-aluminium, rubber-rubber)",
        ));
    }
    let r = uninterrupted(py, || {
        let chain = drillsim::rig::urdf::read(&urdf).map_err(|e| e.to_string())?;
        let id = drillsim::reduce::identify(&chain);
        let text = drillsim::reduce::rom_scenario(&id, &file, model, speed_rpm, pair);
        drillsim::reduce::check::writable(&id, &text)?;
        Ok::<_, String>((text, drillsim::reduce::table(&id)))
    })?;
    r.map_err(|e| input_err(py, &file, e))
}

/// `drillsim calibrate SPEC`: the calibration's result as JSON text (the
/// files are written into `out`, default `out/calibrate/<name>`).
#[pyfunction]
#[pyo3(signature = (spec, *, out = None, threads = 0))]
fn calibrate(
    py: Python<'_>,
    spec: PathBuf,
    out: Option<PathBuf>,
    threads: usize,
) -> PyResult<String> {
    use drillsim::calibrate;
    let file = spec.display().to_string();
    let (s, text) = calibrate::load(&spec).map_err(|e| input_err(py, &file, e.msg))?;
    let out = out.unwrap_or_else(|| PathBuf::from("out/calibrate").join(&s.name));
    let opts = calibrate::Options {
        out: out.clone(),
        threads: drillsim::sweep::limits::cap_threads(threads, |_| {}),
        progress: drillsim::progress::Mode::Off,
    };
    let (r, signal) = interruptible(py, || calibrate::calibrate(&s, &text, &opts));
    if let Some(e) = signal {
        return Err(e);
    }
    let cal = r.map_err(|e| match e.exit {
        drillsim::exit::Exit::BadInput => input_err(py, &file, e.msg),
        _ => PyRuntimeError::new_err(e.msg),
    })?;
    let best = &cal.evaluations[cal.best];
    let params: Vec<_> = s
        .parameters
        .iter()
        .zip(&best.values)
        .zip(&cal.intervals)
        .map(|((p, v), (lo, hi))| serde_json::json!({"key": p.key, "value": v, "low": lo, "high": hi}))
        .collect();
    let json = serde_json::json!({
        "name": cal.name,
        "out": out.display().to_string(),
        "rig": cal.rig.name,
        "chi2": best.chi2,
        "parameters": params,
        "evaluations": cal.evaluations.len(),
        "resumed": cal.resumed,
    });
    Ok(json.to_string())
}

/// `drillsim continue`: the branch of steady states through the state the
/// scenario's run ends in, continued in `param` to `to`; writes the folder
/// (`out`, default `out/continue/<name>`) and returns `(branches_csv,
/// points_csv, summary_text, folder)`.
#[pyfunction]
#[pyo3(signature = (scenario, to, *, param = "drive.speed_rpm", out = None, max_points = 200, ds_max = 0.1))]
fn continue_(
    py: Python<'_>,
    scenario: &PyScenario,
    to: f64,
    param: &str,
    out: Option<PathBuf>,
    max_points: usize,
    ds_max: f64,
) -> PyResult<(String, String, String, String)> {
    use drillsim::bifurcation::{self, outputs};
    let sc = scenario.sc.clone();
    let file = sc.source.clone();
    if !to.is_finite() {
        return Err(argument_err(
            py,
            "to",
            &to.to_string(),
            "must be a finite number",
        ));
    }
    if max_points < 2 {
        return Err(argument_err(
            py,
            "max_points",
            &max_points.to_string(),
            "must be at least 2",
        ));
    }
    if !(ds_max > 0.0 && ds_max.is_finite()) {
        return Err(argument_err(
            py,
            "ds_max",
            &ds_max.to_string(),
            "must be positive",
        ));
    }
    let from =
        bifurcation::problem::param_value(&sc, param).map_err(|e| input_err(py, &file, e))?;
    if from == to {
        return Err(argument_err(
            py,
            "to",
            &to.to_string(),
            &format!("the scenario's {param} is already {from}; give the branch's other end"),
        ));
    }
    let dir = out.unwrap_or_else(|| PathBuf::from("out/continue").join(&sc.name));
    let settings = drillsim::continuation::branch::Settings::limited(max_points, ds_max);
    let req = bifurcation::Request {
        scenario: sc,
        key: param.to_string(),
        to,
        settings,
    };
    bifurcation::problem::check(&req).map_err(|e| input_err(py, &file, e))?;
    let (r, signal) = interruptible(py, || {
        let _lock = outputs::take_folder(&dir).map_err(|e| match e {
            outputs::TakeError::Target(e) => e.to_string(),
            outputs::TakeError::Io(e) => e.to_string(),
            outputs::TakeError::Locked(e) => e.to_string(),
        })?;
        let study =
            bifurcation::continue_scenario(&req, &mut |_, _| {}).map_err(|e| e.to_string())?;
        outputs::write(&dir, &req, &study, Vec::new()).map_err(|e| e.to_string())?;
        Ok::<_, String>((
            outputs::branches_csv(&study),
            outputs::points_csv(&study),
            bifurcation::summary(&study, &dir),
            dir.display().to_string(),
        ))
    });
    if let Some(e) = signal {
        return Err(e);
    }
    r.map_err(PyRuntimeError::new_err)
}

/// The contact-state names by code (the `state` column's values).
#[pyfunction]
fn contact_states() -> Vec<&'static str> {
    use drillsim::model::contact::ContactState;
    [ContactState::Free, ContactState::Stick, ContactState::Slip]
        .iter()
        .map(|s| s.as_str())
        .collect()
}

/// Asks the library to stop the runs in progress, as SIGINT does.
#[pyfunction]
fn request_stop() {
    drillsim::interrupt::request();
}

/// The Python module.
#[pymodule]
fn _drillsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("COLUMNS", Sample::COLUMNS.to_vec())?;
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(contact_states, m)?)?;
    m.add_function(wrap_pyfunction!(request_stop, m)?)?;
    m.add_function(wrap_pyfunction!(model, m)?)?;
    m.add_function(wrap_pyfunction!(reduce, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(continue_, m)?)?;
    Ok(())
}

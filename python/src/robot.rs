//! `paratol.Robot`: a loaded robot and the library's operations on it. Tables are returned
//! as the library writes them (results.csv, population.csv, …, as text), so the Python
//! side reads exactly the columns and values the command line writes.

use std::path::{Path, PathBuf};

use pyo3::prelude::*;

use paratol::analysis::{PoseSettings, Robot as Core};
use paratol::kin::{assemble_grid, Grid};
use paratol::model::{GeomMode, PopulationOverride};
use paratol::problem::SourceSet;
use paratol::report::results;

use crate::errors::{to_py, usage};

/// A source set by its `--sources` name (one study: `all` or `clearances`).
pub fn source_set(py: Python<'_>, name: &str) -> PyResult<SourceSet> {
    match name {
        "all" => Ok(SourceSet::All),
        "clearances" => Ok(SourceSet::Clearances),
        _ => Err(usage(
            py,
            format!("sources `{name}`: expected `all` or `clearances`"),
        )),
    }
}

/// Worker threads: the count asked for (at least one), or every core.
pub fn threads(py: Python<'_>, asked: Option<usize>) -> PyResult<usize> {
    match asked {
        Some(0) => Err(usage(py, "threads: at least 1".into())),
        Some(n) => Ok(n),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

/// A robot: the tolerance file's model with its leg graph and variable layout.
#[pyclass(module = "paratol._native", name = "Robot", frozen)]
pub struct Robot {
    pub core: Core,
}

#[pymethods]
impl Robot {
    /// Load a tolerance file and its robot (`urdf` overrides the file's `robot:`).
    #[staticmethod]
    #[pyo3(signature = (tolerances, urdf = None))]
    fn load(py: Python<'_>, tolerances: PathBuf, urdf: Option<PathBuf>) -> PyResult<Robot> {
        let core = py
            .allow_threads(|| Core::load(&tolerances, urdf.as_deref()))
            .map_err(|e| to_py(py, e))?;
        Ok(Robot { core })
    }

    /// Load from the texts of a tolerance file and a URDF; the names are those the
    /// messages give (file:line).
    #[staticmethod]
    #[pyo3(signature = (tolerances, urdf, tolerances_name = "robot.yaml", urdf_name = "robot.urdf"))]
    fn from_strings(
        py: Python<'_>,
        tolerances: &str,
        urdf: &str,
        tolerances_name: &str,
        urdf_name: &str,
    ) -> PyResult<Robot> {
        let model = paratol::model::load_from_str(
            tolerances,
            Path::new(tolerances_name),
            Some((urdf, Path::new(urdf_name))),
        )
        .map_err(|e| to_py(py, e))?;
        Ok(Robot {
            core: Core::new(model),
        })
    }

    /// The robot's name in its URDF.
    #[getter]
    fn name(&self) -> String {
        self.core.model.tree.name.clone()
    }

    /// The workspace grid's axes (platform coordinates or actuated joints), grid order.
    #[getter]
    fn axes(&self) -> Vec<String> {
        paratol::sweep::at::axis_names(&self.core.model)
    }

    /// results.csv's coordinate column names (with their units), grid order.
    #[getter]
    fn columns(&self) -> Vec<String> {
        paratol::kin::grid::column_names(&self.core.model)
    }

    /// The grid's poses: one row per pose, one coordinate per axis (SI).
    fn grid(&self, py: Python<'_>) -> PyResult<Vec<Vec<f64>>> {
        let grid = Grid::new(&self.core.model).map_err(|e| to_py(py, e))?;
        Ok(grid.poses.into_iter().map(|p| p.coords).collect())
    }

    /// `check --json`'s report (JSON text); an `AssemblyError` when the initial pose
    /// does not assemble.
    fn check_json(&self, py: Python<'_>) -> PyResult<String> {
        let report = py
            .allow_threads(|| crate::check::check_report(&self.core))
            .map_err(|e| to_py(py, e))?;
        serde_json::to_string(&report).map_err(|e| usage(py, e.to_string()))
    }

    /// The one-row results.csv (text) of the pose at `at` (`x=-100mm,z=-500mm`, or the
    /// coordinates in grid order, SI).
    #[pyo3(signature = (at, sources = "all"))]
    fn analyse_pose_csv(&self, py: Python<'_>, at: AtArg, sources: &str) -> PyResult<String> {
        let set = source_set(py, sources)?;
        let model = &self.core.model;
        let (coords, prescribed) = match at {
            AtArg::Text(t) => paratol::sweep::at::parse_at(model, &t),
            AtArg::Values(v) => paratol::sweep::at::prescribed(model, &v).map(|p| (v, p)),
        }
        .map_err(|e| to_py(py, e))?;
        py.allow_threads(|| {
            let pose = self.core.pose_at(&prescribed);
            let result = paratol::analysis::pose_result(
                &self.core,
                &pose,
                &coords,
                &PoseSettings::new(set),
            )?;
            results::results_csv(model, &result)
        })
        .map_err(|e| to_py(py, e))
    }

    /// The sweep of the whole grid (the GIL released): results.csv and summary.json as
    /// `paratol analyze` writes them (text).
    #[pyo3(signature = (sources = "all", threads = None))]
    fn sweep_csv(
        &self,
        py: Python<'_>,
        sources: &str,
        threads: Option<usize>,
    ) -> PyResult<(String, String)> {
        let set = source_set(py, sources)?;
        let threads = self::threads(py, threads)?;
        let model = &self.core.model;
        if model.population.mode == GeomMode::Draws {
            return Err(usage(
                py,
                format!(
                    "{}: geometric_errors mode `draws`: call population() for a population of robots",
                    model.sources.sidecar.display()
                ),
            ));
        }
        py.allow_threads(|| {
            paratol::analysis::worst::check_request(model, &[set])?;
            let result =
                paratol::analysis::sweep(&self.core, &PoseSettings::new(set), threads, &|| {})?;
            let csv = results::results_csv(model, &result)?;
            let summary = results::summary(model, &result, set.name());
            let json = serde_json::to_string(&summary)
                .map_err(|e| paratol::Error::Usage(format!("summary.json: {e}")))?;
            Ok((csv, json))
        })
        .map_err(|e| to_py(py, e))
    }

    /// A population of robots drawn from the geometric-error bounds (the GIL released):
    /// population.csv, summary.json and (when it holds) yield_curve.csv, as text.
    #[pyo3(signature = (draws = None, seed = None, error_draws = None, threads = None))]
    fn population_csv(
        &self,
        py: Python<'_>,
        draws: Option<usize>,
        seed: Option<u64>,
        error_draws: Option<usize>,
        threads: Option<usize>,
    ) -> PyResult<(String, String, Option<String>)> {
        let threads = self::threads(py, threads)?;
        let mut model = self.core.model.clone();
        model.apply_population(&PopulationOverride {
            mode: Some(GeomMode::Draws),
            draws,
            seed,
        });
        let robot = Core::new(model);
        py.allow_threads(|| crate::population::run(&robot, error_draws, threads))
            .map_err(|e| to_py(py, e))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({:?} from {})",
            self.core.model.tree.name,
            self.core.model.sources.sidecar.display()
        )
    }
}

/// `at`: a `--at` text or the coordinates in grid order (SI).
#[derive(FromPyObject)]
pub enum AtArg {
    Text(String),
    Values(Vec<f64>),
}

/// Every grid assembly of `robot` (warm-started along the grid, as `analyze` does).
pub fn assemblies(robot: &Core) -> paratol::Result<Vec<Option<paratol::kin::Assembly>>> {
    Ok(assemble_grid(&robot.model, &Grid::new(&robot.model)?))
}

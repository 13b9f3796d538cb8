//! Running a study in parallel: every (point, controller) pair is one task on the rayon pool
//! the caller runs in; results are collected by index, never by completion order, so the
//! output does not depend on the thread count.

use std::collections::HashMap;
use std::path::Path;

use rayon::prelude::*;

use super::mismatch_sample::{draw_mismatch, with_draws};
use super::{
    shard_indices, Design, Distributions, Point, Sample, Shard, StudyError, StudyFile, Summary,
    SweepGrid, FORMAT,
};
use crate::bench::{prepare, Prepared};
use crate::plan::PlanSummary;
use crate::plant::{Mismatch, PlantOptions};
use crate::record::NullRecorder;
use crate::scenario::{ControllerSpec, Scenario};
use crate::sim::{Disturbances, Metrics};

/// Called once per finished controller run (from any thread): drives a progress bar.
pub type Progress<'a> = &'a (dyn Fn() + Sync);

/// One run as a task: which prepared scenario, which controller, with which knobs.
struct Task<'a> {
    prep: &'a Prepared,
    name: &'a str,
    spec: &'a ControllerSpec,
    plant: PlantOptions,
    /// The plant's perturbations (the scenario's, with a Monte Carlo run's draws).
    mismatch: Mismatch,
    offset: Vec<f64>,
    disturbances: Disturbances,
}

impl Task<'_> {
    /// The run's metrics; a setup error (e.g. an unreachable start point) becomes a `fault`
    /// run, so every run of a study has a status.
    fn run(&self) -> Metrics {
        self.prep
            .run_one_mismatched(
                self.name,
                self.spec,
                &self.plant,
                &self.mismatch,
                &self.offset,
                &self.disturbances,
                &mut NullRecorder,
            )
            .unwrap_or_else(|e| fault(self.name, self.spec, self.prep.plan.duration, e))
    }
}

fn fault(
    name: &str,
    spec: &ControllerSpec,
    plan_duration: f64,
    e: impl std::fmt::Display,
) -> Metrics {
    Metrics::fault(
        name,
        spec.kind(),
        plan_duration,
        format!("the run could not be set up: {e}"),
    )
}

/// Runs the tasks on the current rayon pool and returns their metrics in task order.
fn run_tasks(tasks: &[Task], progress: Progress) -> Vec<Metrics> {
    tasks
        .par_iter()
        .with_max_len(1)
        .map(|t| {
            let m = t.run();
            progress();
            m
        })
        .collect()
}

/// Groups task metrics (point-major) into points.
fn into_points(
    heads: Vec<(usize, Vec<f64>, Option<Sample>)>,
    metrics: Vec<Metrics>,
    per_point: usize,
) -> Vec<Point> {
    let mut it = metrics.into_iter();
    heads
        .into_iter()
        .map(|(index, values, sample)| Point {
            index,
            values,
            sample,
            runs: it.by_ref().take(per_point).collect(),
            mismatch: Default::default(),
        })
        .collect()
}

fn controllers(s: &Scenario) -> Vec<(String, String)> {
    s.controllers
        .iter()
        .map(|(n, c)| (n.clone(), c.kind().to_string()))
        .collect()
}

/// The number of controller runs a study (or shard) of `points` points makes.
pub fn run_count(scenario: &Scenario, points: usize) -> usize {
    points * scenario.controllers.len()
}

/// A Monte Carlo study of `prep`'s scenario over `dist`: run `i` draws its parameters from
/// `(dist.seed, i)` alone ([`Sample::draw`]); every controller sees the same draw. With a
/// shard, only the shard's runs.
pub fn run_montecarlo(
    prep: &Prepared,
    dist: &Distributions,
    shard: Option<Shard>,
    progress: Progress,
) -> Result<StudyFile, StudyError> {
    let s = &prep.scenario;
    dist.check(s)?;
    dist.check_reachable(prep)?;
    prep.check_mismatch_ranges(&dist.mismatch)?;
    let heads: Vec<(usize, Vec<f64>, Option<Sample>)> = shard_indices(shard, dist.runs)
        .into_iter()
        .map(|i| (i, Vec::new(), Some(Sample::draw(dist, i))))
        .collect();
    // The drawn mismatch of each run (from its own generator: see `mismatch_sample`).
    let draws: Vec<indexmap::IndexMap<String, f64>> = heads
        .iter()
        .map(|(i, _, _)| draw_mismatch(&dist.mismatch, dist.seed, *i))
        .collect();
    let tasks: Vec<Task> = heads
        .iter()
        .zip(&draws)
        .flat_map(|((_, _, sample), drawn)| {
            let sample = sample.expect("a Monte Carlo point has a sample");
            let mismatch = with_draws(&s.mismatch, drawn);
            s.controllers.iter().map(move |(name, spec)| Task {
                prep,
                name,
                spec,
                mismatch: mismatch.clone(),
                plant: sample.plant(&s.plant),
                offset: sample.offset(&s.normal_offset),
                disturbances: sample.disturbances(&s.disturbance),
            })
        })
        .collect();
    let metrics = run_tasks(&tasks, progress);
    let mut points = into_points(heads, metrics, s.controllers.len());
    for (p, drawn) in points.iter_mut().zip(draws) {
        p.mismatch = drawn;
    }
    Ok(finish(
        s,
        Design::MonteCarlo {
            distributions: dist.clone(),
        },
        dist.runs,
        shard,
        Some(PlanSummary::of(&prep.plan)),
        points,
    ))
}

/// Checks every combination of `grid` on `base` (the overrides apply and validate) and
/// returns the overridden scenarios of the given indices.
pub fn sweep_scenarios(
    base: &Scenario,
    grid: &SweepGrid,
    indices: &[usize],
) -> Result<Vec<Scenario>, StudyError> {
    let dir = base.file.parent().unwrap_or(Path::new("."));
    // Each axis on its own first, so an error names the axis rather than a combination.
    for axis in &grid.axes {
        for &v in &axis.values {
            let o: Vec<(String, toml::Value)> = axis
                .keys
                .iter()
                .map(|k| (k.clone(), super::axis::toml_number(v)))
                .collect();
            Scenario::from_str(&base.text, &base.file, dir, &o).map_err(|e| StudyError::Axis {
                arg: format!("{}={v}", axis.key),
                message: e.to_string(),
            })?;
        }
    }
    indices
        .iter()
        .map(|&i| {
            Scenario::from_str(&base.text, &base.file, dir, &grid.overrides(i)).map_err(|e| {
                StudyError::Axis {
                    arg: grid
                        .axes
                        .iter()
                        .zip(grid.values(i))
                        .map(|(a, v)| format!("{}={v}", a.key))
                        .collect::<Vec<_>>()
                        .join(" "),
                    message: e.to_string(),
                }
            })
        })
        .collect()
}

/// A sweep of `base` over `grid`: every combination (of the shard) with every controller.
/// The plan is computed once per distinct value of the plan axes ([`SweepGrid::plan_key`]),
/// and shared read-only by the runs that use it.
pub fn run_sweep(
    base: &Scenario,
    grid: &SweepGrid,
    shard: Option<Shard>,
    progress: Progress,
) -> Result<StudyFile, StudyError> {
    let indices = shard_indices(shard, grid.len());
    let scenarios = sweep_scenarios(base, grid, &indices)?;
    // One plan per distinct plan key, prepared in parallel.
    let mut group_of: Vec<usize> = Vec::with_capacity(indices.len());
    let mut first_of_group: Vec<usize> = Vec::new();
    let mut seen: HashMap<Vec<u64>, usize> = HashMap::new();
    for (j, &i) in indices.iter().enumerate() {
        let g = *seen.entry(grid.plan_key(i)).or_insert_with(|| {
            first_of_group.push(j);
            first_of_group.len() - 1
        });
        group_of.push(g);
    }
    let plans: Vec<Prepared> = first_of_group
        .par_iter()
        .map(|&j| prepare(&scenarios[j]))
        .collect::<Result<_, _>>()?;
    // Each combination: its own scenario, the plan of its group.
    let views: Vec<Prepared> = scenarios
        .into_iter()
        .zip(&group_of)
        .map(|(scenario, &g)| {
            let p = &plans[g];
            Prepared {
                scenario,
                urdf: p.urdf.clone(),
                plant_urdf: p.plant_urdf.clone(),
                chain: p.chain.clone(),
                path: p.path.clone(),
                plan: p.plan.clone(),
                geometry: p.geometry.clone(),
                z: p.z,
                #[cfg(feature = "sabotage")]
                substitute: p.substitute.clone(),
            }
        })
        .collect();
    // A combination a single run would refuse (an unreachable start point) is refused here,
    // before any run, rather than faulting every run of it.
    for (prep, &i) in views.iter().zip(&indices) {
        prep.initial_state(&prep.scenario.normal_offset)
            .and_then(|_| prep.plant_chain(&prep.scenario.mismatch).map(|_| ()))
            .map_err(|e| StudyError::Axis {
                arg: grid
                    .axes
                    .iter()
                    .zip(grid.values(i))
                    .map(|(a, v)| format!("{}={v}", a.key))
                    .collect::<Vec<_>>()
                    .join(" "),
                message: e.to_string(),
            })?;
    }
    let tasks: Vec<Task> = views
        .iter()
        .flat_map(|prep| {
            let s = &prep.scenario;
            s.controllers.iter().map(move |(name, spec)| Task {
                prep,
                name,
                spec,
                plant: s.plant,
                mismatch: s.mismatch.clone(),
                offset: s.normal_offset.clone(),
                disturbances: s.disturbance,
            })
        })
        .collect();
    let metrics = run_tasks(&tasks, progress);
    let heads = indices.iter().map(|&i| (i, grid.values(i), None)).collect();
    let points = into_points(heads, metrics, base.controllers.len());
    let plan = if grid.has_plan_axis() {
        None
    } else if let Some(p) = plans.first() {
        Some(PlanSummary::of(&p.plan))
    } else {
        // An empty shard: the plan of the base scenario keeps its header equal to the others'.
        Some(PlanSummary::of(&prepare(base)?.plan))
    };
    Ok(finish(
        base,
        Design::Sweep { grid: grid.clone() },
        grid.len(),
        shard,
        plan,
        points,
    ))
}

fn finish(
    s: &Scenario,
    design: Design,
    total_points: usize,
    shard: Option<Shard>,
    plan: Option<PlanSummary>,
    points: Vec<Point>,
) -> StudyFile {
    let controllers = controllers(s);
    StudyFile {
        format: FORMAT.to_string(),
        bench_version: super::study_file::BENCH_VERSION.to_string(),
        scenario_hash: super::study_file::scenario_hash(&s.text),
        scenario: s.name.clone(),
        scenario_file: s.file.display().to_string(),
        scenario_text: s.text.clone(),
        design,
        total_points,
        shard,
        plan,
        summary: Summary::of(&controllers, &points),
        controllers,
        points,
    }
}

//! What a CI system and a reviewer read of a gate run: the bounds of `check` (and of
//! `montecarlo`) as JUnit XML ([`junit`]), and a static HTML report of `check` and `run`
//! ([`HtmlReport`]: inline SVG figures, the bound table, links to the recordings) built from
//! the runs as a [`ReportRecorder`] saw them. [`Gate`] is what the commands feed, scenario by
//! scenario. `docs/ci.md` puts both in a CI job.

mod gate;
mod html;
pub(crate) mod junit;
mod series;

pub(crate) use gate::Gate;
pub(crate) use series::Tee;

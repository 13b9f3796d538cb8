//! The recording stream: set up (a file through the bench's own sink, and a viewer with
//! `--spawn`), the logging calls the rest of the recorder uses, and the close (blueprint,
//! flush, footer). The first error is kept and reported by [`Stream::finish`].

use std::hash::Hasher;
use std::path::{Path, PathBuf};

use rerun::{
    EntityPath, EntityPathPart, RecordingStream, RecordingStreamBuilder, Scalars, TimeCell,
    TimeColumn,
};

use super::blueprint::{self, Node};
use super::rrd_sink::RrdFile;
use super::{APP_ID, RERUN_VERSION, TIMELINE};
use crate::record::RecordError;

/// The entity path of `parts`.
pub(super) fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

/// The stream of one recording and the file it writes.
pub(super) struct Stream {
    rec: Option<RecordingStream>,
    /// The file the stream's sink writes; finished after the stream is dropped.
    rrd: RrdFile,
    file: PathBuf,
    error: Option<RecordError>,
}

impl Stream {
    /// Writes the finished file to `file` instead.
    pub(super) fn retarget(&mut self, file: &std::path::Path) {
        self.file = file.to_path_buf();
        self.rrd.retarget(file);
    }

    /// Creates the recording `name` writing `file`; with `spawn`, also starts a `rerun` viewer
    /// found on PATH and streams to it.
    pub(super) fn create(file: PathBuf, name: &str, spawn: bool) -> Result<Self, RecordError> {
        let builder = RecordingStreamBuilder::new(APP_ID).recording_name(name);
        let viewer = if spawn { Some(spawn_viewer()?) } else { None };
        // The file through a sink the bench controls (see `rrd_sink`): no flush can hang.
        let (rrd, sink) = RrdFile::create(&file, viewer)?;
        let rec = builder
            .buffered()
            .map_err(|e| RecordError::rerun(&file, e))?;
        rec.set_sink(sink);
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Ok(Stream {
            rec: Some(rec),
            rrd,
            file,
            error: None,
        })
    }

    /// The file being written.
    pub(super) fn file(&self) -> &Path {
        &self.file
    }

    /// Whether the stream is still open (not yet finished).
    pub(super) fn is_open(&self) -> bool {
        self.rec.is_some()
    }

    fn check<T, E: std::fmt::Display>(&mut self, r: Result<T, E>) {
        if let Err(e) = r {
            if self.error.is_none() {
                self.error = Some(RecordError::rerun(&self.file, e));
            }
        }
    }

    pub(super) fn log_static(&mut self, p: EntityPath, what: &dyn rerun::AsComponents) {
        let Some(rec) = &self.rec else { return };
        let r = rec.log_static(p, what);
        self.check(r);
    }

    pub(super) fn log_at(&mut self, t_ns: i64, p: EntityPath, what: &dyn rerun::AsComponents) {
        let Some(rec) = &self.rec else { return };
        rec.set_time(TIMELINE, TimeCell::from_duration_nanos(t_ns));
        let r = rec.log(p, what);
        self.check(r);
    }

    /// A series of `per_row` scalars at each of `t`.
    pub(super) fn send_scalars(
        &mut self,
        p: EntityPath,
        t: &[i64],
        values: &[f64],
        per_row: usize,
    ) {
        let Some(rec) = &self.rec else { return };
        if t.is_empty() || per_row == 0 || values.len() != t.len() * per_row {
            return;
        }
        let times = TimeColumn::new_duration_nanos(TIMELINE, t.iter().copied());
        let r = Scalars::new(values.iter().copied())
            .columns(std::iter::repeat_n(per_row, t.len()))
            .map_err(|e| e.to_string())
            .and_then(|cols| {
                rec.send_columns(p, [times], cols)
                    .map_err(|e| e.to_string())
            });
        self.check(r);
    }

    /// Sends `layout` as the blueprint of the recording `name`, flushes and closes the file.
    /// Called once; later calls return `Ok` (or the error kept since).
    pub(super) fn finish(&mut self, name: &str, layout: &Node) -> Result<(), RecordError> {
        let Some(rec) = self.rec.take() else {
            return match self.error.take() {
                Some(e) => Err(e),
                None => Ok(()),
            };
        };
        let r = blueprint::send(
            &rec,
            APP_ID,
            &format!("{name}_blueprint"),
            blueprint_seed(name),
            layout,
            TIMELINE,
        );
        self.check(r);
        let r = rec.flush_with_timeout(std::time::Duration::from_secs(30));
        self.check(r);
        drop(rec);
        // The footer, then the rename into place (or, after an error, nothing replaces the
        // previous recording).
        if let Err(e) = self.rrd.finish() {
            self.error.get_or_insert(e);
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// The seed of the blueprint's ids: the 64-bit FNV-1a hash of the recording's name, so that the
/// same scenario gets the same blueprint ids in every recording.
fn blueprint_seed(name: &str) -> u64 {
    let mut h = fnv::FnvHasher::default();
    h.write(name.as_bytes());
    h.finish()
}

/// Starts a `rerun` viewer found on PATH and returns the sink that streams to it.
fn spawn_viewer() -> Result<rerun::sink::GrpcSink, RecordError> {
    let info = rerun::spawn(&rerun::SpawnOptions::default()).map_err(|e| RecordError::Spawn {
        message: e.to_string(),
        version: RERUN_VERSION,
    })?;
    // A viewer that cannot open a window exits at once; streaming to it would block.
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], info.port));
    let listening = (0..50).any(|_| {
        let ok = std::net::TcpStream::connect_timeout(&addr, std::time::Duration::from_millis(200))
            .is_ok();
        if !ok {
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
        ok
    });
    if !listening {
        return Err(RecordError::Spawn {
            message: format!(
                "a `rerun` viewer was started but is not listening on {addr} \
                 (it needs a display; without one, record to a file and open it \
                 elsewhere, or run `rerun --serve-web` on the file)"
            ),
            version: RERUN_VERSION,
        });
    }
    let uri: rerun::external::re_uri::ProxyUri =
        format!("rerun+http://127.0.0.1:{}/proxy", info.port)
            .parse()
            .map_err(|e| RecordError::Spawn {
                message: format!("bad viewer address: {e}"),
                version: RERUN_VERSION,
            })?;
    Ok(rerun::sink::GrpcSink::new(uri))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blueprint_seed_is_the_fnv1a_hash_of_the_name() {
        // FNV-1a (64 bit) test vectors, and the seed of `paper_friction` as the hand-written
        // hash gave it before the crate: the same blueprint ids as before.
        assert_eq!(blueprint_seed(""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(blueprint_seed("a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(blueprint_seed("foobar"), 0x8594_4171_f739_67e8);
        assert_eq!(blueprint_seed("paper_friction"), 0x119e_5b57_5d01_7150);
    }
}

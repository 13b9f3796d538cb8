//! The `.rrd` file sink: Rerun's own encoder writing synchronously into a file the bench owns.
//!
//! Rerun's `FileSink` writes on a background thread and its flush waits for that thread; when
//! a write fails (a full disk) the thread stops and the flush never returns. This sink encodes
//! each message on the caller's thread, keeps the first write error and drops everything after
//! it, so a flush always returns and [`RrdFile::finish`] reports the error naming the file.
//! The bytes go to a temporary file renamed into place only when the footer is written.
//!
//! With `--spawn` the same messages are also forwarded to a viewer over gRPC.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rerun::external::re_build_info::CrateVersion;
use rerun::external::re_log_encoding::{Encoder, EncodingOptions};
use rerun::log::LogMsg;
use rerun::sink::{GrpcSink, LogSink, SinkFlushError};

use crate::record::{AtomicFile, RecordError};

/// The encoder and the first error.
struct State {
    encoder: Option<Encoder<BufWriter<File>>>,
    error: Option<String>,
}

impl State {
    fn fail(&mut self, e: impl std::fmt::Display) {
        if self.error.is_none() {
            self.error = Some(e.to_string());
        }
        // Nothing more is written: the file is incomplete and will not be renamed into place.
        if let Some(enc) = self.encoder.take() {
            // Unwrap the writer so the encoder's Drop does not try to write its footer.
            let _ = enc.into_inner();
        }
    }
}

/// The file side: created before the recording stream, finished after it is dropped.
pub struct RrdFile {
    file: PathBuf,
    atomic: Option<AtomicFile>,
    state: Arc<Mutex<State>>,
}

/// The [`LogSink`] half, handed to the recording stream.
struct RrdSink {
    state: Arc<Mutex<State>>,
    viewer: Option<GrpcSink>,
}

fn lock(state: &Mutex<State>) -> std::sync::MutexGuard<'_, State> {
    state.lock().unwrap_or_else(|p| p.into_inner())
}

impl LogSink for RrdSink {
    fn send(&self, msg: LogMsg) {
        if let Some(v) = &self.viewer {
            v.send(msg.clone());
        }
        let mut st = lock(&self.state);
        if let Some(enc) = st.encoder.as_mut() {
            if let Err(e) = enc.append(&msg) {
                st.fail(e);
            }
        }
    }

    fn flush_blocking(&self, timeout: Duration) -> Result<(), SinkFlushError> {
        if let Some(v) = &self.viewer {
            // The viewer is best effort: a slow or closed viewer never stops the file.
            let _ = v.flush_blocking(timeout.min(Duration::from_secs(5)));
        }
        let mut st = lock(&self.state);
        if let Some(enc) = st.encoder.as_mut() {
            if let Err(e) = enc.flush_blocking() {
                st.fail(e);
            }
        }
        match &st.error {
            Some(e) => Err(SinkFlushError::failed(e.clone())),
            None => Ok(()),
        }
    }
}

impl RrdFile {
    /// Creates the temporary file beside `file` and returns the sink to give the stream.
    pub fn create(
        file: &Path,
        viewer: Option<GrpcSink>,
    ) -> Result<(RrdFile, Box<dyn LogSink>), RecordError> {
        let (f, atomic) =
            AtomicFile::create_regular(file).map_err(|source| RecordError::Create {
                file: file.to_path_buf(),
                source,
            })?;
        let encoder = Encoder::new_eager(
            CrateVersion::LOCAL,
            EncodingOptions::PROTOBUF_COMPRESSED,
            BufWriter::new(f),
        )
        .map_err(|e| RecordError::rerun(file, e))?;
        let state = Arc::new(Mutex::new(State {
            encoder: Some(encoder),
            error: None,
        }));
        let sink = RrdSink {
            state: state.clone(),
            viewer,
        };
        Ok((
            RrdFile {
                file: file.to_path_buf(),
                atomic: Some(atomic),
                state,
            },
            Box::new(sink),
        ))
    }

    /// Writes the finished file to `file` instead (see [`AtomicFile::retarget`]).
    pub fn retarget(&mut self, file: &Path) {
        self.file = file.to_path_buf();
        if let Some(a) = self.atomic.as_mut() {
            a.retarget(file);
        }
    }

    /// Writes the footer, syncs and renames the file into place (call after the recording
    /// stream is flushed and dropped). On any error the temporary file is removed and the
    /// previous recording of the name stays.
    pub fn finish(&mut self) -> Result<(), RecordError> {
        let Some(mut atomic) = self.atomic.take() else {
            return Ok(());
        };
        let mut st = lock(&self.state);
        let result = match st.encoder.take() {
            Some(mut enc) => enc
                .finish()
                .map_err(|e| e.to_string())
                .and_then(|_| enc.into_inner().map_err(|e| e.to_string()))
                .and_then(|w| w.into_inner().map_err(|e| e.error().to_string()))
                .and_then(|mut f| {
                    f.flush()
                        .and_then(|_| crate::record::atomic_file::sync(&f))
                        .map_err(|e| e.to_string())
                }),
            None => Err(st
                .error
                .clone()
                .unwrap_or_else(|| "the recording was not written".into())),
        };
        let result = result.and_then(|_| match st.error.clone() {
            Some(e) => Err(e),
            None => atomic.commit().map_err(|e| e.to_string()),
        });
        if result.is_err() {
            atomic.discard();
        }
        result.map_err(|m| RecordError::rerun(&self.file, m))
    }
}

impl Drop for RrdFile {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

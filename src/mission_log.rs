//! Every run's mission log: one MCAP file per run (`--log DIR`, `--no-log`), with the tree's
//! channels, the tracing log, the tree YAML and the scene as attachments, the run's settings and
//! its outcome as metadata.
//!
//! The file is named after the tree and the wall-clock time the run started
//! (`pick_and_place-2026-12-17T07-31-02Z.mcap`), never overwriting one already there.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, LazyLock};
use std::time::{SystemTime, UNIX_EPOCH};

use rosie_executive::tree_recording::TreeRecording;
use rosie_record::messages::Log;
use rosie_record::{Finished, LogLayer, Protobuf, RecordError, Recorder, RecorderConfig};
use rosie_time::Clock;

static LOG_LAYER: LazyLock<LogLayer> = LazyLock::new(LogLayer::new);

/// The layer `init_logging` installs: it copies log lines into the running mission's log.
pub fn log_layer() -> LogLayer {
    LOG_LAYER.clone()
}

/// The subscriber of an experiment's worker threads: their lines (info and up) go into the
/// running trial's mission log only, never to the console.
pub fn trial_lines() -> impl tracing::Subscriber + Send + Sync {
    use tracing_subscriber::layer::SubscriberExt;
    tracing_subscriber::registry()
        .with(tracing_subscriber::filter::LevelFilter::INFO)
        .with(log_layer())
}

/// `--log DIR` and `--no-log`, for every command that runs missions.
#[derive(clap::Args, Debug, Clone)]
pub struct LogArgs {
    /// Where mission logs go (one MCAP file per run; an experiment puts its trials' in a folder
    /// of its own there).
    #[arg(
        long,
        value_name = "DIR",
        env = "ROSIE_LOG_DIR",
        default_value = "logs"
    )]
    pub log: PathBuf,
    /// Do not record mission logs.
    #[arg(long)]
    pub no_log: bool,
}

/// `--live` and its settings (`rosie run`).
#[cfg(feature = "live")]
#[derive(clap::Args, Debug, Clone)]
pub struct LiveArgs {
    /// Serve the mission over the Foxglove WebSocket protocol as it runs (Foxglove: Open
    /// connection, Foxglove WebSocket, `ws://127.0.0.1:8765`); on the simulator the robot's time
    /// then runs at `--live-pace` times real time.
    #[arg(long)]
    pub live: bool,
    /// Where the live server listens (loopback unless told otherwise; port 0: any free port).
    #[arg(
        long,
        value_name = "HOST:PORT",
        default_value = "127.0.0.1:8765",
        requires = "live"
    )]
    pub live_addr: String,
    /// Robot time per wall-clock second in the simulator while live (1: real time).
    #[arg(long, default_value_t = 1.0, requires = "live")]
    pub live_pace: f64,
    /// Start the mission only once a client has subscribed (at most a minute), so it is seen
    /// from its first step.
    #[arg(long, requires = "live")]
    pub live_wait: bool,
}

impl LogArgs {
    /// The directory, unless logging is off.
    pub fn dir(&self) -> Option<&Path> {
        (!self.no_log).then_some(self.log.as_path())
    }
}

/// What a run's log records about the run itself.
pub struct RunSettings<'a> {
    /// The command (`run`, `experiment table1`).
    pub command: &'a str,
    /// The tree file.
    pub tree_file: &'a Path,
    /// The scene file, if any.
    pub scene_file: Option<&'a Path>,
    /// `sim` or `none`.
    pub backend: &'a str,
    /// The simulator's seed.
    pub seed: Option<u64>,
}

/// A mission log being written.
pub struct MissionLog {
    recorder: Recorder,
    /// Whether this log took the tracing lines (one per process at a time).
    takes_lines: bool,
}

impl MissionLog {
    /// Start a log in `dir` (made if missing) for a run whose clock starts now (the run clock's
    /// zero is the log's epoch), named `name.mcap`, or after the tree and the time.
    pub fn start_named(
        dir: &Path,
        name: Option<&str>,
        settings: &RunSettings<'_>,
    ) -> Result<Self, RecordError> {
        Self::start_with(dir, name, settings, RecorderConfig::default())
    }

    /// As [`MissionLog::start_named`], from a recorder configuration (a live sink).
    pub fn start_with(
        dir: &Path,
        name: Option<&str>,
        settings: &RunSettings<'_>,
        config: RecorderConfig,
    ) -> Result<Self, RecordError> {
        std::fs::create_dir_all(dir).map_err(|source| RecordError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let now = SystemTime::now();
        let stem = settings
            .tree_file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        let stamp = humantime::format_rfc3339_seconds(now)
            .to_string()
            .replace(':', "-");
        let epoch = now.duration_since(UNIX_EPOCH).unwrap_or_default();
        let config = RecorderConfig {
            epoch_since_1970: epoch,
            ..config
        };
        let name = name.map_or_else(|| format!("{stem}-{stamp}"), str::to_string);
        let recorder = create_unique(dir, &name, config)?;
        let at = std::time::Duration::ZERO;
        if let Ok(yaml) = std::fs::read(settings.tree_file) {
            recorder.attach(
                &settings.tree_file.display().to_string(),
                "application/yaml",
                at,
                yaml,
            );
        }
        if let Some(scene) = settings.scene_file
            && let Ok(yaml) = std::fs::read(scene)
        {
            recorder.attach(&scene.display().to_string(), "application/yaml", at, yaml);
        }
        let mut run = BTreeMap::new();
        run.insert("command".into(), settings.command.to_string());
        run.insert("tree".into(), settings.tree_file.display().to_string());
        if let Some(s) = settings.scene_file {
            run.insert("scene".into(), s.display().to_string());
        }
        run.insert("backend".into(), settings.backend.to_string());
        if let Some(seed) = settings.seed {
            run.insert("seed".into(), seed.to_string());
        }
        run.insert("version".into(), env!("CARGO_PKG_VERSION").to_string());
        run.insert("git".into(), env!("ROSIE_GIT_REVISION").to_string());
        run.insert(
            "target".into(),
            format!("{}-{}", std::env::consts::ARCH, std::env::consts::OS),
        );
        recorder.metadata("rosie.run", run);
        Ok(Self {
            recorder,
            takes_lines: false,
        })
    }

    /// The recorder, for the channels of the robot's devices and skills.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// Copy the program's log lines into this log from now on, stamped on `clock` (one log per
    /// process takes them).
    pub fn take_lines(&mut self, clock: Arc<dyn Clock>) -> Result<(), RecordError> {
        let lines = self
            .recorder
            .channel::<Protobuf<Log>>("/log", Protobuf::<Log>::schema())?;
        LOG_LAYER.connect(lines, Arc::new(move || clock.now()));
        self.takes_lines = true;
        Ok(())
    }

    /// Copy this thread's log lines into this log until the guard is dropped (an experiment's
    /// trial: the others run on their own threads into their own logs).
    pub fn take_thread_lines(
        &self,
        clock: Arc<dyn Clock>,
    ) -> Result<rosie_record::ThreadLines, RecordError> {
        let lines = self
            .recorder
            .channel::<Protobuf<Log>>("/log", Protobuf::<Log>::schema())?;
        Ok(LogLayer::connect_thread(
            lines,
            Arc::new(move || clock.now()),
        ))
    }

    /// The tree's channels, as an observer to attach.
    pub fn tree_observer(&self) -> Result<TreeRecording, RecordError> {
        TreeRecording::new(&self.recorder)
    }

    /// Record the outcome and close the file.
    pub fn finish(self, outcome: BTreeMap<String, String>) -> Result<Finished, RecordError> {
        if self.takes_lines {
            LOG_LAYER.disconnect();
        }
        self.recorder.metadata("rosie.outcome", outcome);
        self.recorder.finish()
    }
}

/// `dir/name.mcap`, or `name-2.mcap`, ... when it exists.
fn create_unique(dir: &Path, name: &str, config: RecorderConfig) -> Result<Recorder, RecordError> {
    let mut k = 1u32;
    loop {
        let file = if k == 1 {
            format!("{name}.mcap")
        } else {
            format!("{name}-{k}.mcap")
        };
        let path: PathBuf = dir.join(file);
        match Recorder::create(&path, config.clone()) {
            Err(RecordError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::AlreadyExists && k < 1000 =>
            {
                k += 1;
            }
            other => return other,
        }
    }
}

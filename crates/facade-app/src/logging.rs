//! Log capture: a tracing layer that keeps recent events in a shared buffer for the editor's log
//! panel (events that arrive before the panel exists are kept), and prints warnings and errors to
//! stderr for the CLI.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, OnceLock};

use tracing::field::{Field, Visit};
use tracing_subscriber::layer::{Context, SubscriberExt as _};
use tracing_subscriber::util::SubscriberInitExt as _;

/// One captured event.
#[derive(Clone, Debug)]
pub struct LogEntry {
    pub level: tracing::Level,
    /// Where it came from, e.g. `facade_render::context` or `wgpu_core::device`.
    pub target: String,
    pub message: String,
    /// Seconds since the log started.
    pub time_s: f64,
}

/// A bounded, shared list of log entries.
#[derive(Clone, Default)]
pub struct LogBuffer(Arc<Mutex<VecDeque<LogEntry>>>);

impl LogBuffer {
    /// Entries kept at most; older ones are dropped.
    pub const CAPACITY: usize = 5000;

    pub fn push(&self, entry: LogEntry) {
        let mut q = self
            .0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if q.len() == Self::CAPACITY {
            q.pop_front();
        }
        q.push_back(entry);
    }

    /// A copy of the entries, oldest first.
    pub fn snapshot(&self) -> Vec<LogEntry> {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .cloned()
            .collect()
    }

    /// How many entries are at `level` or more severe.
    pub fn count_at_least(&self, level: tracing::Level) -> usize {
        self.0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .iter()
            .filter(|e| e.level <= level)
            .count()
    }
}

/// The process-wide buffer, created on first use.
pub fn buffer() -> &'static LogBuffer {
    static BUFFER: OnceLock<LogBuffer> = OnceLock::new();
    BUFFER.get_or_init(LogBuffer::default)
}

struct BufferLayer {
    start: std::time::Instant,
}

#[derive(Default)]
struct MessageVisitor(String);

impl Visit for MessageVisitor {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        use std::fmt::Write as _;
        if field.name() == "message" {
            let _ = write!(self.0, "{value:?}");
        } else {
            let _ = write!(self.0, " {}={value:?}", field.name());
        }
    }
}

impl<S: tracing::Subscriber> tracing_subscriber::Layer<S> for BufferLayer {
    fn on_event(&self, event: &tracing::Event<'_>, _ctx: Context<'_, S>) {
        let mut v = MessageVisitor::default();
        event.record(&mut v);
        let meta = event.metadata();
        buffer().push(LogEntry {
            level: *meta.level(),
            target: meta.target().to_owned(),
            message: v.0,
            time_s: self.start.elapsed().as_secs_f64(),
        });
    }
}

/// Installs the global subscriber once: everything at info or above (debug for facade crates)
/// into the buffer, warnings and errors also to stderr. Later calls do nothing.
pub fn init() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        let filter = tracing_subscriber::filter::filter_fn(|m| {
            m.level() <= &tracing::Level::INFO || m.target().starts_with("facade")
        });
        let stderr = tracing_subscriber::fmt::layer()
            .with_writer(std::io::stderr)
            .with_target(false)
            .without_time()
            .with_filter(tracing_subscriber::filter::LevelFilter::WARN);
        let layer = BufferLayer {
            start: std::time::Instant::now(),
        };
        use tracing_subscriber::Layer as _;
        let _ = tracing_subscriber::registry()
            .with(layer.with_filter(filter))
            .with(stderr)
            .try_init();
    });
}

/// For a CLI command run with `--verbose`: information lines and above on stderr, as
/// ` INFO ...` (the editor keeps its own subscriber, [`init`], and shows them in its log
/// panel). Without it a CLI command installs no subscriber: its warnings and errors are
/// printed directly.
pub fn init_cli_verbose() {
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_max_level(tracing::Level::INFO)
        .with_target(false)
        .without_time()
        .try_init();
}

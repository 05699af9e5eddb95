//! The console's two formats as a `tracing-subscriber` layer: PX4-like lines for people
//! (`INFO  [vehicle 2] t=12.345 Armed by external command`) and JSON lines for harnesses
//! (`{"level":"INFO","target":"x4::vehicle","sysid":2,"t":12.345,"message":"…"}`).
//!
//! Written here rather than with `tracing-subscriber`'s own formatter because both formats
//! must be deterministic (`x4 sim`'s `events.jsonl` is compared byte for byte across runs):
//! no wall-clock timestamp, no thread name, fields in the order the event recorded them.

use std::fmt::Write as _;
use std::io::Write;
use std::sync::Mutex;
use tracing::field::{Field, Visit};
use tracing::{Event, Subscriber};
use tracing_subscriber::layer::{Context, Layer};

/// How the console writes an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// One PX4-like line: level, who, simulation time, message, other fields as `key=value`.
    Text,
    /// One JSON object per line: `level`, `target`, `sysid`, `t`, `message`, then any
    /// other field in the order the event recorded it.
    Json,
}

/// A layer writing every event it is given to `out` in `format`, one line each.
pub struct ConsoleLayer<W> {
    format: Format,
    out: Mutex<W>,
}

impl<W: Write> ConsoleLayer<W> {
    /// Writes to `out` (stderr, a file, a test's buffer) in `format`.
    pub fn new(format: Format, out: W) -> Self {
        ConsoleLayer {
            format,
            out: Mutex::new(out),
        }
    }
}

/// One recorded field value, kept in its own type so JSON gets numbers as numbers.
#[derive(Debug, Clone)]
enum Value {
    U(u64),
    I(i64),
    F(f64),
    B(bool),
    S(String),
}

/// The fields of one event, in recording order.
#[derive(Default)]
struct Fields(Vec<(&'static str, Value)>);

impl Visit for Fields {
    fn record_f64(&mut self, field: &Field, value: f64) {
        self.0.push((field.name(), Value::F(value)));
    }
    fn record_i64(&mut self, field: &Field, value: i64) {
        self.0.push((field.name(), Value::I(value)));
    }
    fn record_u64(&mut self, field: &Field, value: u64) {
        self.0.push((field.name(), Value::U(value)));
    }
    fn record_bool(&mut self, field: &Field, value: bool) {
        self.0.push((field.name(), Value::B(value)));
    }
    fn record_str(&mut self, field: &Field, value: &str) {
        self.0.push((field.name(), Value::S(value.to_owned())));
    }
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        self.0.push((field.name(), Value::S(format!("{value:?}"))));
    }
}

impl Fields {
    fn get(&self, name: &str) -> Option<&Value> {
        self.0.iter().find(|(n, _)| *n == name).map(|(_, v)| v)
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::U(v) => write!(f, "{v}"),
            Value::I(v) => write!(f, "{v}"),
            Value::F(v) => write!(f, "{v}"),
            Value::B(v) => write!(f, "{v}"),
            Value::S(v) => f.write_str(v),
        }
    }
}

/// The PX4-like line: `LEVEL [who] t=S.mmm message key=value…`.
fn text_line(level: &tracing::Level, target: &str, fields: &Fields) -> String {
    let mut s = format!("{:<5} ", level.as_str());
    let who = match (target, fields.get("sysid")) {
        (super::LEADER, _) => "leader".to_string(),
        (_, Some(id)) => format!("vehicle {id}"),
        _ => target.to_string(),
    };
    s += &format!("[{who}]");
    if let Some(Value::F(t)) = fields.get("t") {
        s += &format!(" t={t:.3}");
    }
    if let Some(m) = fields.get("message") {
        s += &format!(" {m}");
    }
    for (name, v) in &fields.0 {
        if !matches!(*name, "sysid" | "t" | "message") {
            match v {
                Value::S(text) if text.contains(' ') => s += &format!(" {name}={text:?}"),
                _ => s += &format!(" {name}={v}"),
            }
        }
    }
    s.push('\n');
    s
}

/// Where a field goes in a JSON line: who and when first, then what, then the rest.
fn rank(name: &str) -> u8 {
    match name {
        "sysid" => 0,
        "t" => 1,
        "message" => 2,
        _ => 3,
    }
}

/// The JSON line: level, target, `sysid`, `t`, `message`, then the other fields in
/// recording order.
fn json_line(level: &tracing::Level, target: &str, fields: &Fields) -> String {
    let mut ordered: Vec<&(&'static str, Value)> = fields.0.iter().collect();
    ordered.sort_by_key(|(name, _)| rank(name));
    let quote = |s: &str| serde_json::Value::from(s).to_string();
    let mut s = format!(
        "{{\"level\":{},\"target\":{}",
        quote(level.as_str()),
        quote(target)
    );
    for (name, v) in ordered {
        let value = match v {
            Value::U(n) => n.to_string(),
            Value::I(n) => n.to_string(),
            // JSON has no NaN or infinity: those become null
            Value::F(x) => serde_json::Value::from(*x).to_string(),
            Value::B(b) => b.to_string(),
            Value::S(text) => quote(text),
        };
        // a write to a String cannot fail
        if write!(s, ",{}:{value}", quote(name)).is_err() {
            unreachable!("writing to a String");
        }
    }
    s += "}\n";
    s
}

impl<S: Subscriber, W: Write + 'static> Layer<S> for ConsoleLayer<W> {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let mut fields = Fields::default();
        event.record(&mut fields);
        let meta = event.metadata();
        let line = match self.format {
            Format::Text => text_line(meta.level(), meta.target(), &fields),
            Format::Json => json_line(meta.level(), meta.target(), &fields),
        };
        let mut out = self.out.lock().unwrap_or_else(|p| p.into_inner());
        if out
            .write_all(line.as_bytes())
            .and_then(|()| out.flush())
            .is_err()
        {
            // the console's reader is gone (a closed pipe, a full disk): there is no one
            // left to tell, and the simulation must not stop for its console
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use tracing_subscriber::layer::SubscriberExt;

    /// A writer the test keeps a handle on.
    #[derive(Clone, Default)]
    struct Buffer(Arc<Mutex<Vec<u8>>>);

    impl Write for Buffer {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(b);
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn capture(format: Format, f: impl FnOnce()) -> String {
        let buf = Buffer::default();
        let sub = tracing_subscriber::registry().with(ConsoleLayer::new(format, buf.clone()));
        tracing::subscriber::with_default(sub, f);
        String::from_utf8(buf.0.lock().unwrap().clone()).unwrap()
    }

    fn flight() {
        use autopilot::hal::TimeUs;
        use tracing::Level;
        super::super::vehicle(
            Level::INFO,
            2,
            TimeUs(12_345_000),
            "Armed by external command",
            Some("gcs 255/190"),
        );
        super::super::vehicle(
            Level::WARN,
            2,
            TimeUs(13_000_000),
            "Takeoff denied: \"x\"",
            None,
        );
        super::super::leader(
            TimeUs(500_000),
            "formation leader: engaging 3 of 3 vehicles",
        );
    }

    #[test]
    fn text_lines_read_like_px4s_console() {
        assert_eq!(
            capture(Format::Text, flight),
            "INFO  [vehicle 2] t=12.345 Armed by external command by=\"gcs 255/190\"\n\
             WARN  [vehicle 2] t=13.000 Takeoff denied: \"x\"\n\
             INFO  [leader] t=0.500 formation leader: engaging 3 of 3 vehicles\n"
        );
    }

    #[test]
    fn json_lines_keep_numbers_numbers_and_escape_text() {
        let out = capture(Format::Json, flight);
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(
            lines[0],
            r#"{"level":"INFO","target":"x4::vehicle","sysid":2,"t":12.345,"message":"Armed by external command","by":"gcs 255/190"}"#
        );
        assert_eq!(
            lines[1],
            r#"{"level":"WARN","target":"x4::vehicle","sysid":2,"t":13.0,"message":"Takeoff denied: \"x\""}"#
        );
        assert!(
            lines[2].contains(r#""target":"x4::leader","sysid":250,"t":0.5"#),
            "{}",
            lines[2]
        );
    }
}

//! Time responses as text other tools read: CSV (`time_s` then one column per output, named as
//! the model names them) and JSON (`{"time_s": [...], "outputs": {"body_accel": [...]}}` plus
//! units and how the run was made), written as they are formatted through a `put` function
//! (a file, stdout, or a string). The responses come from `time`.

use std::fmt::Write as _;

use serde_json::{Map, Value};

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::time::response::TimeSink;
use crate::time::TimeResponse;

/// Appends the shortest round-trip form of `v` (zmij: several times faster than `Display`;
/// finite values only reach here, the runs refuse the others).
fn push_number(text: &mut String, buf: &mut zmij::Buffer, v: f64) {
    text.push_str(buf.format(v));
}

/// A [`TimeSink`] writing CSV rows with a `time_s,<output>,...` header; `put` gets kilobytes at a
/// time and returns false when the reader has gone (the run then stops).
pub struct TimeCsv<P: FnMut(&str) -> Result<bool>> {
    put: P,
    text: String,
    numbers: zmij::Buffer,
    n_channels: usize,
}

impl<P: FnMut(&str) -> Result<bool>> TimeCsv<P> {
    /// A CSV writer that hands its text to `put` (false: the reader went away).
    pub fn new(put: P) -> Self {
        TimeCsv {
            put,
            text: String::new(),
            numbers: zmij::Buffer::new(),
            n_channels: 0,
        }
    }
}

impl<P: FnMut(&str) -> Result<bool>> TimeSink for TimeCsv<P> {
    fn start(&mut self, channels: &[Channel], _method: &str) -> Result<()> {
        self.n_channels = channels.len();
        self.text.clear();
        self.text.push_str("time_s");
        for c in channels {
            self.text.push(',');
            self.text.push_str(&c.name);
        }
        self.text.push('\n');
        (self.put)(&self.text).map(|_| ())
    }

    fn block(&mut self, time_s: &[f64], values: &[f64]) -> Result<bool> {
        self.text.clear();
        let ny = self.n_channels;
        for (k, t) in time_s.iter().enumerate() {
            push_number(&mut self.text, &mut self.numbers, *t);
            for v in &values[k * ny..(k + 1) * ny] {
                self.text.push(',');
                push_number(&mut self.text, &mut self.numbers, *v);
            }
            self.text.push('\n');
        }
        (self.put)(&self.text)
    }
}

/// The CSV text of a whole response.
pub fn time_csv(r: &TimeResponse) -> String {
    let mut s = String::new();
    let mut csv = TimeCsv::new(|chunk: &str| {
        s.push_str(chunk);
        Ok(true)
    });
    // the String sink cannot fail
    let _ = r.feed(&mut csv);
    drop(csv);
    s
}

/// Writes the JSON document through `put`; `context` (model, road, controller, …) comes first at
/// the top level, then `time_s`, `outputs`, `units`, `method` and `solver_stats`.
pub fn write_time_json(
    r: &TimeResponse,
    context: &Map<String, Value>,
    put: &mut dyn FnMut(&str) -> Result<bool>,
) -> Result<()> {
    let mut text = String::from("{");
    for (k, v) in context {
        let _ = write!(text, "{}:{},", js(k), js(v));
    }
    text.push_str("\"time_s\":");
    let mut numbers = zmij::Buffer::new();
    let mut array = |text: &mut String, put: &mut dyn FnMut(&str) -> Result<bool>, xs: &[f64]| {
        text.push('[');
        for (i, x) in xs.iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            push_number(text, &mut numbers, *x);
            if text.len() > 1 << 16 {
                if !put(text)? {
                    return Ok(false);
                }
                text.clear();
            }
        }
        text.push(']');
        Ok::<bool, Error>(true)
    };
    if !array(&mut text, put, &r.time_s)? {
        return Ok(());
    }
    text.push_str(",\"outputs\":{");
    for (i, (c, v)) in r.channels.iter().zip(&r.values).enumerate() {
        if i > 0 {
            text.push(',');
        }
        let _ = write!(text, "{}:", js(&*c.name));
        if !array(&mut text, put, v)? {
            return Ok(());
        }
    }
    text.push_str("},\"units\":{");
    for (i, c) in r.channels.iter().enumerate() {
        if i > 0 {
            text.push(',');
        }
        let _ = write!(text, "{}:{}", js(&*c.name), js(&c.unit));
    }
    let _ = writeln!(
        text,
        "}},\"method\":{},\"solver_stats\":{}}}",
        js(&r.method),
        js(&r.stats)
    );
    put(&text).map(|_| ())
}

/// Compact JSON of a small value (names, units, statistics).
fn js<T: serde::Serialize + ?Sized>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

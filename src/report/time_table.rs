//! Time responses as text other tools read: CSV (`time_s` then one column per output, named as
//! the model names them) and JSON (`{"time_s": [...], "outputs": {"body_accel": [...]}}` plus
//! units and how the run was made). The responses come from `time`.

use serde_json::{json, Map, Value};

use crate::time::TimeResponse;

/// CSV with a `time_s,<output>,...` header; numbers in Rust's shortest round-trip form.
pub fn time_csv(r: &TimeResponse) -> String {
    let mut s = String::with_capacity(r.time_s.len() * (r.channels.len() + 1) * 12);
    s.push_str("time_s");
    for c in &r.channels {
        s.push(',');
        s.push_str(&c.name);
    }
    s.push('\n');
    for (k, t) in r.time_s.iter().enumerate() {
        s.push_str(&t.to_string());
        for v in &r.values {
            s.push(',');
            s.push_str(&v[k].to_string());
        }
        s.push('\n');
    }
    s
}

/// The JSON document; `context` (model, road, controller, …) is merged in at the top level.
pub fn time_json(r: &TimeResponse, context: Map<String, Value>) -> Value {
    let mut outputs = Map::new();
    let mut units = Map::new();
    for (c, v) in r.channels.iter().zip(&r.values) {
        outputs.insert(c.name.to_string(), json!(v));
        units.insert(c.name.to_string(), json!(c.unit));
    }
    let mut doc = context;
    doc.insert("time_s".into(), json!(r.time_s));
    doc.insert("outputs".into(), Value::Object(outputs));
    doc.insert("units".into(), Value::Object(units));
    doc.insert("method".into(), json!(r.method));
    doc.insert("solver_stats".into(), json!(r.stats));
    Value::Object(doc)
}

//! Sweep rows as text other tools read: CSV with each unit in the header and JSON lines. The
//! rows themselves come from `sweep`.

use serde_json::{json, Map, Value};

use crate::sweep::{Cell, Outcome};

/// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn cell_text(c: &Cell) -> String {
    match c {
        Cell::Int(i) => i.to_string(),
        Cell::Num(v) => v.to_string(),
        Cell::Text(s) => csv_field(s),
        Cell::Empty => String::new(),
    }
}

/// CSV; the header (written by shard 1 only, so shards concatenate) names each unit.
pub fn sweep_csv(keys: &[String], outcomes: &[Outcome], header: bool) -> String {
    let mut s = String::new();
    let mut wrote_header = !header;
    for o in outcomes {
        if let Outcome::Done { index, values, row } = o {
            if !wrote_header {
                let mut cols = vec!["design_index".to_string()];
                cols.extend(keys.iter().map(|k| csv_field(k)));
                cols.extend(row.iter().map(|c| {
                    csv_field(&match c.unit.as_str() {
                        "" | "1" => c.name.clone(),
                        u => format!("{} [{u}]", c.name),
                    })
                }));
                s.push_str(&cols.join(","));
                s.push('\n');
                wrote_header = true;
            }
            let mut cells = vec![index.to_string()];
            cells.extend(values.iter().map(|v| v.to_string()));
            cells.extend(row.iter().map(|c| cell_text(&c.value)));
            s.push_str(&cells.join(","));
            s.push('\n');
        }
    }
    s
}

/// One JSON object per design: index, the varied values, then every metric.
pub fn sweep_jsonl(keys: &[String], outcomes: &[Outcome]) -> String {
    let mut s = String::new();
    for o in outcomes {
        if let Outcome::Done { index, values, row } = o {
            let mut obj = Map::new();
            obj.insert("design_index".into(), json!(index));
            for (k, v) in keys.iter().zip(values) {
                obj.insert(k.clone(), json!(v));
            }
            for c in row {
                obj.insert(
                    c.name.clone(),
                    serde_json::to_value(&c.value).unwrap_or(Value::Null),
                );
            }
            s.push_str(&Value::Object(obj).to_string());
            s.push('\n');
        }
    }
    s
}

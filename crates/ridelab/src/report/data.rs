//! Machine-readable report data: the JSON document and the CSV table behind the plots, with the
//! finiteness check serde_json does not do (it writes NaN and inf as `null` silently).

use serde_json::{json, Value};

use crate::analysis::coupling::{DesignComparison, COUPLING_INDEXES};
use crate::error::{Error, Result};
use crate::model::Model;

/// `data.json`: the model as understood, the metrics, and every curve of every design.
pub fn comparison_json(model: &Model, cmp: &DesignComparison) -> Result<Value> {
    let comparison = serde_json::to_value(cmp).map_err(Error::from)?;
    let doc = json!({
        "model": model.to_json(),
        "index_definitions": COUPLING_INDEXES,
        "comparison": comparison,
    });
    ensure_no_null(&doc, "$")?;
    Ok(doc)
}

/// Fails on any `null` that is not explained: in our documents a null is either an infinite
/// or inapplicable result marked by a sibling `"reason"` string, or a NaN/inf that serde_json hid.
pub fn ensure_no_null(v: &Value, path: &str) -> Result<()> {
    match v {
        Value::Null => Err(Error::Numerical(format!("{path} is not a finite number"))),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| ensure_no_null(x, &format!("{path}[{i}]"))),
        Value::Object(o) => {
            // a null is explained by a `reason` beside it, or by its own `<key>_reason`
            let explained = o.get("reason").is_some_and(Value::is_string);
            let own_reason = |k: &str| o.get(&format!("{k}_reason")).is_some_and(Value::is_string);
            o.iter()
                .filter(|(k, x)| !((explained || own_reason(k)) && x.is_null()))
                .try_for_each(|(k, x)| ensure_no_null(x, &format!("{path}.{k}")))
        }
        _ => Ok(()),
    }
}

/// `indexes.csv`: `freq_hz` then one column `<design>.<index>` per curve, full precision.
pub fn comparison_csv(cmp: &DesignComparison) -> String {
    let mut out = String::from("freq_hz");
    for d in &cmp.designs {
        for c in &d.indexes {
            out.push_str(&format!(",{}.{}", d.design, c.key));
        }
    }
    out.push('\n');
    for (k, f) in cmp.freq_hz.iter().enumerate() {
        out.push_str(&f.to_string());
        for d in &cmp.designs {
            for c in &d.indexes {
                out.push(',');
                out.push_str(&c.values[k].to_string());
            }
        }
        out.push('\n');
    }
    out
}

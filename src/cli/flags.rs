//! The library's parameter names as this command line's flags: the library names a parameter
//! it was given in backticks (`` `duration_s` ``, `` `road.waviness` ``, `` `method = spectral` ``),
//! and every message the CLI prints goes through [`as_flags`], so a command-line user reads `--duration-s`,
//! `--road waviness`, `--method spectral`. Which flag sets which parameter is the CLI's
//! business (`cli::*` builds the library's parameters from these flags).

/// Library parameter → the flag that sets it (every subcommand spells a parameter the same way).
const FLAGS: &[(&str, &str)] = &[
    ("amp_m", "--amp-m"),
    ("coherence", "--coherence"),
    ("controller", "--controller"),
    ("dt_s", "--dt-s"),
    ("duration_s", "--duration-s"),
    ("fmax_hz", "--fmax-hz"),
    ("force", "--force"),
    ("freq_hz", "--freq-hz"),
    ("gd_n0", "--gd-n0"),
    ("independent_tracks", "--independent-tracks"),
    ("max_settle_s", "--max-settle-s"),
    ("method", "--method"),
    ("out", "--out"),
    ("outputs", "--outputs"),
    ("rear_road", "--rear-road"),
    ("road", "--road"),
    ("settings.memory_limit_bytes", super::MEMORY_LIMIT_ENV),
    ("settle.max_s", "--max-settle-s"),
    ("settle.settle_s", "--settle-s"),
    ("settle.tolerance", "--tolerance"),
    ("samples", "--samples"),
    ("settle_s", "--settle-s"),
    ("shard", "--shard"),
    ("speed_m_s", "--speed-m-s"),
    ("tolerance", "--tolerance"),
    ("travel_limit_m", "--travel-limit-m"),
    ("vary", "--vary"),
    ("waviness", "--waviness"),
];

/// `name` (a parameter, or `parameter.key` for a key of a SPEC) as its flag, if it has one:
/// `duration_s` → `--duration-s`, `controller.c_min` → `--controller c_min`.
fn flag(name: &str) -> Option<String> {
    if let Some((_, f)) = FLAGS.iter().find(|(p, _)| *p == name) {
        return Some(f.to_string());
    }
    let (head, key) = match name.split_once('.') {
        Some((h, k)) => (h, Some(k)),
        None => (name, None),
    };
    let f = FLAGS.iter().find(|(p, _)| *p == head)?.1;
    Some(match key {
        Some(k) => format!("{f} {k}"),
        None => f.to_string(),
    })
}

/// `text` with every backticked parameter (`` `duration_s` ``, `` `road.waviness` ``,
/// `` `method = spectral` ``) written as the flag that sets it (`--duration-s`,
/// `--road waviness`, `--method spectral`); other backticked text is left as it is.
pub(crate) fn as_flags(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('`') {
        let Some(len) = rest[open + 1..].find('`') else {
            break;
        };
        let span = &rest[open + 1..open + 1 + len];
        let (name, value) = match span.split_once(" = ") {
            Some((n, v)) => (n, Some(v)),
            None => (span, None),
        };
        out.push_str(&rest[..open]);
        match (flag(name), value) {
            (Some(f), Some(v)) => {
                out.push_str(&f);
                out.push(' ');
                out.push_str(v);
            }
            (Some(f), None) => out.push_str(&f),
            (None, _) => out.push_str(&rest[open..open + len + 2]),
        }
        rest = &rest[open + len + 2..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_become_flags_and_other_text_stays() {
        assert_eq!(
            as_flags("`duration_s` = -1: must be > 0"),
            "--duration-s = -1: must be > 0"
        );
        assert_eq!(as_flags("`controller.c_min` = 2"), "--controller c_min = 2");
        assert_eq!(as_flags("model = x"), "model = x");
        assert_eq!(as_flags("`duration_s` / `dt_s`"), "--duration-s / --dt-s");
        assert_eq!(
            as_flags("shorten `duration_s`, or use `method = spectral`; `x` stays"),
            "shorten --duration-s, or use --method spectral; `x` stays"
        );
        assert_eq!(as_flags("an odd ` stays"), "an odd ` stays");
        assert_eq!(
            as_flags("a longer `settle.max_s`"),
            "a longer --max-settle-s"
        );
        assert_eq!(as_flags("`road.waviness` = 2"), "--road waviness = 2");
    }
}

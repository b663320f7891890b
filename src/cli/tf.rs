//! `ridelab tf`: zero-pole-gain form and polynomials of one channel (for display).

use ridelab::plot::units::significant;
use ridelab::{Input, Output};
use std::fmt::Write;

use clap::ValueEnum;

use ridelab::lti::{ComplexValue, TransferFunction};
use ridelab::report::data::ensure_no_null;
use ridelab::{Error, Result};

/// Shown at the end of `ridelab tf --help` (each is run by the tests).
pub const EXAMPLES: &str = "Examples:\n  ridelab tf --input road_front --output body_accel\n  ridelab tf --model data/ali2023_quarter_car.json --input road --output body_accel --format json";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    model: super::ModelArg,
    /// Design (half car: coupled, dual_damper, ideal_decoupled; quarter car: passive).
    #[arg(long, value_name = "NAME")]
    design: Option<String>,
    /// Input channel, e.g. road_front.
    #[arg(long, value_name = "NAME")]
    input: String,
    /// Output channel, e.g. pitch_accel.
    #[arg(long, value_name = "NAME")]
    output: String,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Format {
    Text,
    Json,
}

pub fn run(a: Args) -> Result<()> {
    let model = a.model.load()?;
    let sys = model.state_space(a.design.as_deref())?;
    let tf = TransferFunction::of_channel(&sys, Output(&a.output), Input(&a.input))?;
    match a.format {
        Format::Json => {
            let v = serde_json::to_value(&tf).map_err(Error::from)?;
            ensure_no_null(&v, "$")?;
            say!("{}", serde_json::to_string_pretty(&v).map_err(Error::from)?);
        }
        Format::Text => say_raw!("{}", text(&tf)),
    }
    Ok(())
}

fn roots(v: &[ComplexValue]) -> String {
    if v.is_empty() {
        return "  (none)\n".into();
    }
    v.iter()
        .map(|z| {
            format!(
                "  {:>14.6} {:+14.6}j rad/s   |s|/2π = {:.4} Hz\n",
                z.re,
                z.im,
                z.re.hypot(z.im) / std::f64::consts::TAU
            )
        })
        .collect()
}

/// `c_0 s^n + ... + c_n`, seven significant figures, each sign written once (`- 2.098721e5 s^6`,
/// not `+ -2.098721e5 s^6`).
fn poly(c: &[f64]) -> String {
    let deg = c.len().saturating_sub(1);
    let mut s = String::new();
    for (i, x) in c.iter().enumerate() {
        let term = match deg - i {
            0 => significant(x.abs(), 7),
            1 => format!("{} s", significant(x.abs(), 7)),
            p => format!("{} s^{p}", significant(x.abs(), 7)),
        };
        let sign = if x.is_sign_negative() { "-" } else { "+" };
        if i == 0 {
            s.push_str(&if sign == "-" {
                format!("-{term}")
            } else {
                term
            });
        } else {
            s.push_str(&format!(" {sign} {term}"));
        }
    }
    s
}

fn text(tf: &TransferFunction) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "H(s) = {} / {}  [{}]", tf.output, tf.input, tf.unit);
    if tf.identically_zero {
        let _ = writeln!(s, "identically zero: this input does not reach this output");
        return s;
    }
    let _ = writeln!(s, "gain: {:.9e}", tf.gain);
    let _ = write!(s, "zeros ({}):\n{}", tf.zeros.len(), roots(&tf.zeros));
    let _ = write!(s, "poles ({}):\n{}", tf.poles.len(), roots(&tf.poles));
    if tf.cancelled_pairs > 0 {
        let _ = writeln!(
            s,
            "{} pole-zero pairs cancelled (modes this channel cannot see or excite)",
            tf.cancelled_pairs
        );
    }
    if let (Some(n), Some(d)) = (&tf.numerator, &tf.denominator) {
        let _ = writeln!(s, "numerator:   {}", poly(n));
        let _ = writeln!(s, "denominator: {}", poly(d));
    }
    let _ = writeln!(
        s,
        "(for display: ridelab computes responses from the state space, not from these)"
    );
    s
}

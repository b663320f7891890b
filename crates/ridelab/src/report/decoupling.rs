//! The "What would decouple this car?" section of a half car's report, from
//! [`crate::decouple::Decoupling`] (the numbers are computed there).

use std::fmt::Write;

use crate::decouple::{Decoupling, Leakage};

fn cells(l: &Leakage, base: &Leakage) -> String {
    let pct = |a: f64, b: f64| {
        if b > 0.0 {
            format!("{:+.1} %", 100.0 * (a / b - 1.0))
        } else {
            "–".into()
        }
    };
    format!(
        "{:.4e} | {} | {:.4e} | {}",
        l.rear_body_accel_rms_m_s2,
        pct(l.rear_body_accel_rms_m_s2, base.rear_body_accel_rms_m_s2),
        l.rear_travel_rms_m,
        pct(l.rear_travel_rms_m, base.rear_travel_rms_m)
    )
}

/// The section in Markdown: each change and the rear leakage it leaves beside today's.
pub fn decoupling_markdown(d: &Decoupling) -> String {
    let mut md = format!(
        "## What would decouple this car?\n\nThe front road reaches the rear body through the coupling K_c = {:.2} kg m (DI = {:.4}). The leakage is the RMS of the rear body's acceleration and of the rear travel with the front road as the only input ({}; exact Lyapunov route). At DI = 1 a force at one axle does not move the body over the other, so the inertia or the centre of gravity that gives it decouples exactly (the leakage left is rounding).\n\n| change | value now | value for the answer | change | rear_body_accel RMS [m/s²] | vs now | rear_travel RMS [m] | vs now |\n|---|---|---|---|---|---|---|---|\n",
        d.coupling_coefficient_kg_m, d.dynamic_index, d.road
    );
    let base = &d.leakage_now;
    let _ = writeln!(
        md,
        "| none (the coupled car) | – | – | – | {} |",
        cells(base, base)
    );
    let i = &d.inertia;
    let _ = writeln!(
        md,
        "| pitch inertia J = M a b (`{}`) | {:.1} kg m² | {:.1} kg m² | {:+.1} % | {} |",
        i.key,
        i.now,
        i.for_di_1,
        i.change_percent,
        cells(&i.leakage, base)
    );
    match &d.centre_of_gravity {
        Some(c) => {
            let _ = writeln!(
                md,
                "| centre of gravity, wheelbase kept (`{}`) | {:.4} m | {:.4} m | {:+.1} % | {} |",
                c.key,
                c.now,
                c.for_di_1,
                c.change_percent,
                cells(&c.leakage, base)
            );
        }
        None => {
            let _ = writeln!(
                md,
                "| centre of gravity, wheelbase kept | – | none: J/M exceeds L²/4, no place on the wheelbase gives DI = 1 | – | – | – | – | – |"
            );
        }
    }
    let dd = &d.dual_damper;
    let _ = writeln!(
        md,
        "| Zhang's dual damper, gain now | – | {:.2} kg m | – | {} |",
        dd.gain_now_kg_m,
        cells(&dd.leakage_now, base)
    );
    let _ = writeln!(
        md,
        "| Zhang's dual damper, best gain | {:.2} kg m | {:.2} kg m | – | {} |\n",
        dd.gain_now_kg_m,
        dd.best_gain_kg_m,
        cells(&dd.leakage_at_best, base)
    );
    let _ = writeln!(
        md,
        "The dual damper drives the wheels with ±g φ'' (eq. 19): it cannot stop the body's own coupling, and its best gain leaves {:.1} % of today's rear-body acceleration. Changing the mass distribution does what the controller cannot.\n",
        100.0 * dd.leakage_at_best.rear_body_accel_rms_m_s2 / base.rear_body_accel_rms_m_s2
    );
    md
}

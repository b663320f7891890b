//! Seed 001's built-in study (`ridelab study`): the committed copy is current, and its numbers
//! agree with an independent route — the quarter-car closed form for the transmissibility peaks,
//! and that closed form integrated against the ISO 8608 spectrum for the RMS values.

use crate::common;

use common::*;
use ridelab::{QuarterCar, Vehicle};
use ridelab_studies::ali2023::{ali2023_model, render_ali2023_study, run_ali2023, ALI2023_LEVELS};

fn variant(values: &[f64]) -> QuarterCar {
    let Vehicle::QuarterCar(mut q) = ali2023_model().unwrap().vehicle else {
        panic!("a quarter car")
    };
    q.spring_stiffness_n_per_m = values[0];
    q.damping_n_s_per_m = values[1];
    q.unsprung_mass_kg = values[2];
    q
}

fn column(header: &[&str], row: &[&str], name: &str) -> f64 {
    let i = header
        .iter()
        .position(|h| h.split(' ').next() == Some(name))
        .unwrap_or_else(|| panic!("no column {name}"));
    row[i].parse().unwrap()
}

#[test]
fn committed_study_is_current() {
    let files = render_ali2023_study(&ali2023_model().unwrap()).unwrap();
    assert_report_dir_current(
        "reports/ali2023_study",
        &files,
        "regenerate with `cargo run --release -- study` and commit",
    );
}

#[test]
fn study_numbers_match_the_closed_form() {
    let (rows, front, csv) = run_ali2023(&ali2023_model().unwrap()).unwrap();
    assert_eq!(rows.len(), 27);
    let lines: Vec<&str> = csv.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    // Class C (G_d(n0) = 256e-6 m³, n0 = 0.1 /m, w = 2) at 20 m/s: G(f) = G_d n0² v / f².
    let (gd, n0, v) = (256e-6, 0.1, 20.0);
    for line in &lines[1..] {
        let cells: Vec<&str> = line.split(',').collect();
        let values: Vec<f64> = ALI2023_LEVELS
            .iter()
            .map(|(key, _, _)| column(&header, &cells, key))
            .collect();
        let q = variant(&values);
        let accel = |f: f64| {
            let w = std::f64::consts::TAU * f;
            quarter_car_closed_form(&q, f).0.norm() * w * w
        };
        // Peak on the study's grid: 400 linear points 0.1–20 Hz.
        let peak = (0..400)
            .map(|k| accel(0.1 + 19.9 * k as f64 / 399.0))
            .fold(0.0, f64::max);
        let got = column(&header, &cells, "peak_body_accel_per_road");
        assert!(
            (got - peak).abs() <= 1e-9 * peak,
            "{values:?}: peak {got} vs {peak}"
        );
        // RMS by trapezoidal quadrature of the closed form on a log grid, 1e-3 to 1e4 Hz
        // (the integrand falls as 1/f² beyond wheel hop, so the tail past 1e4 Hz is < 1e-6).
        let n = 200_000;
        let f = |k: usize| 10f64.powf(-3.0 + 7.0 * k as f64 / n as f64);
        let g = |x: f64| accel(x).powi(2) * gd * n0 * n0 * v / (x * x);
        let var: f64 = (0..n)
            .map(|k| 0.5 * (g(f(k)) + g(f(k + 1))) * (f(k + 1) - f(k)))
            .sum();
        let got = column(&header, &cells, "rms_body_accel");
        assert!(
            (got - var.sqrt()).abs() <= 1e-5 * got,
            "{values:?}: rms {got} vs quadrature {}",
            var.sqrt()
        );
    }
    // The front by brute force over the three objectives.
    let brute: Vec<usize> = (0..rows.len())
        .filter(|&i| {
            !rows.iter().any(|r| {
                (0..3).all(|o| r.objectives[o] <= rows[i].objectives[o])
                    && (0..3).any(|o| r.objectives[o] < rows[i].objectives[o])
            })
        })
        .collect();
    assert_eq!(front, brute);
    assert!(!front.is_empty() && front.len() < rows.len());
}

#[test]
fn study_command_writes_its_directory_and_refuses_a_foreign_one() {
    let dir = scratch_dir("study_cli");
    let out = dir.join("study");
    let o = out.to_str().unwrap();
    assert!(ok_stdout(&["study", "--out", o]).contains("wrote 8 files"));
    assert!(out.join("tradeoff.svg").exists() && out.join("study.csv").exists());
    assert!(
        out.join("claims.json").exists(),
        "the study carries its claims ledger"
    );
    ok_stdout(&["study", "--out", o]); // its own directory: replaced
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let r = run_cli(&["study", "--out", foreign.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("--force"));
    assert!(!foreign.join("study.csv").exists());
}

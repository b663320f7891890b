//! ISO 8608 profiles in the time domain against their definitions: the FFT realisation's line
//! spectrum and variance (Parseval and the closed-form band integral), its agreement with the
//! direct sum of its own lines, the cosine synthesis as the reference with the same statistics,
//! the delayed rear wheel read from the same realisation, and the second track's coherence.

use std::f64::consts::TAU;

use realfft::RealFftPlanner;
use ridelab::road::RoadSpectrum;
use ridelab::time::random_road::{
    Coherence, RandomProfile, Synthesis, FFT_NODE_SPACING_M, ISO8608_BAND_CYCLES_PER_M,
};
use ridelab::time::RoadSignal;

fn fft_profile(class: char, waviness: f64, seed: u64, t_end: f64) -> RandomProfile {
    let g = RoadSpectrum::class(class)
        .unwrap()
        .with_waviness(waviness)
        .unwrap();
    let mut p = RandomProfile::with_synthesis(g, 20.0, seed, Synthesis::Fft).unwrap();
    p.tabulate(t_end).unwrap();
    p
}

/// The profile on its own nodes over one period (s_j = j·Δs), read through the public API.
fn nodes(p: &RandomProfile) -> Vec<f64> {
    let n = (p.period_m().unwrap() / FFT_NODE_SPACING_M).round() as usize;
    (0..n)
        .map(|j| p.value_rate(j as f64 * FFT_NODE_SPACING_M / p.speed_m_s).0)
        .collect()
}

#[test]
fn fft_profile_has_the_band_variance_exactly_and_its_lines_periodogram() {
    for (class, w) in [('C', 2.0), ('E', 2.5), ('A', 1.5)] {
        let p = fft_profile(class, w, 3, 10.0);
        let g = p.spectrum;
        let (lo, hi) = ISO8608_BAND_CYCLES_PER_M;
        // Σ a²/2 is ∫ G_d dn over the band (each line carries its cell's integral): rounding only
        let want = g.band_variance_m2(lo, hi);
        assert!(
            (p.variance_m2() / want - 1.0).abs() < 1e-12,
            "{class} w={w}: {} vs {want}",
            p.variance_m2()
        );
        // the closed form itself against a fine midpoint rule of G_d
        let m = 2_000_000;
        let dn = (hi - lo) / m as f64;
        let mid: f64 = (0..m)
            .map(|i| g.spatial_psd(lo + (i as f64 + 0.5) * dn) * dn)
            .sum();
        assert!((mid / want - 1.0).abs() < 1e-8, "{mid} vs {want}");
        // Parseval: the mean square over one period of the realisation is Σ a²/2 (1e-9: the
        // FFT's rounding over 2^16 nodes)
        let z = nodes(&p);
        let ms = z.iter().map(|x| x * x).sum::<f64>() / z.len() as f64;
        assert!((ms / p.variance_m2() - 1.0).abs() < 1e-9, "{ms}");
        // the periodogram: a forward FFT of the nodes gives each line's amplitude back and
        // nothing outside the band
        let n = z.len();
        let mut input = z.clone();
        let mut spec = vec![num_complex::Complex64::new(0.0, 0.0); n / 2 + 1];
        RealFftPlanner::<f64>::new()
            .plan_fft_forward(n)
            .process(&mut input, &mut spec)
            .unwrap();
        let length_m = n as f64 * FFT_NODE_SPACING_M;
        let amp = |k: usize| 2.0 * spec[k].norm() / n as f64;
        let sigma = p.variance_m2().sqrt();
        let mut lines = 0;
        for (freq, a, phase) in p.lines() {
            let k = (freq * length_m).round() as usize;
            assert!(
                (amp(k) - a).abs() <= 1e-9 * sigma,
                "line {k}: {} vs {a}",
                amp(k)
            );
            let got_phase = spec[k].arg();
            let d = (got_phase - phase).rem_euclid(TAU);
            assert!(d.min(TAU - d) < 1e-6, "phase of line {k}");
            lines += 1;
        }
        let in_band = |k: usize| {
            p.lines()
                .any(|(f, _, _)| (f * length_m).round() as usize == k)
        };
        let stray = (0..spec.len())
            .filter(|&k| !in_band(k))
            .map(amp)
            .fold(0.0f64, f64::max);
        assert!(stray <= 1e-12 * sigma, "energy outside the band: {stray:e}");
        assert!(lines > 1000, "{lines} lines");
    }
}

#[test]
fn fft_table_equals_the_direct_sum_of_its_lines_and_repeats_with_its_period() {
    // The Hermite table (2π n_max Δs = 0.139) against the sum of the same cosines at off-node
    // points: (0.139)⁴/384 ≈ 1e-6 of the shortest wave in value, one power looser in rate.
    let p = fft_profile('C', 2.0, 5, 10.0);
    let sigma = p.variance_m2().sqrt();
    let (mut worst_x, mut worst_v, mut sigma_v) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..4000 {
        let t = 0.000_613_7 * k as f64;
        let (x, v) = p.value_rate(t);
        let (xd, vd) = p.direct_value_rate(t);
        sigma_v += vd * vd / 4000.0;
        worst_x = worst_x.max((x - xd).abs());
        worst_v = worst_v.max((v - vd).abs());
    }
    assert!(worst_x <= 1e-6 * sigma, "value {worst_x:e} of {sigma:e}");
    assert!(worst_v <= 1e-4 * sigma_v.sqrt(), "rate {worst_v:e}");
    // periodic: one period later (and earlier, where the delayed rear reads it) is the same road
    let period_s = p.period_m().unwrap() / p.speed_m_s;
    for t in [0.1234, 3.3, 9.87] {
        let (a, b, c) = (
            p.value_rate(t).0,
            p.value_rate(t + period_s).0,
            p.value_rate(t - period_s).0,
        );
        assert!((a - b).abs() <= 1e-12 * sigma && (a - c).abs() <= 1e-12 * sigma);
    }
    // a longer run realises a longer road (no stretch comes round twice within the run)
    let long = fft_profile('C', 2.0, 5, 60.0);
    assert!(long.period_m().unwrap() >= 60.0 * 20.0);
    assert!(p.period_m().unwrap() >= 10.0 * 20.0);
}

#[test]
fn both_syntheses_have_the_class_statistics() {
    // The cosine sum (the reference, 20 000 midpoint lines) and the FFT profile hold the same
    // variance, ∫ G_d dn, to the midpoint rule's 1e-4 (the FFT exactly); over a 600 s run the
    // sample variance of each is within ±20 % of it (≈ 130 of the 90 m waves: statistical, > 3 σ).
    let g = RoadSpectrum::class('C').unwrap();
    let (lo, hi) = ISO8608_BAND_CYCLES_PER_M;
    let want = g.band_variance_m2(lo, hi);
    let fine = RandomProfile::new('C', 20.0, 3, 20_000).unwrap();
    assert!((fine.variance_m2() / want - 1.0).abs() < 1e-4);
    // 500 cosines (midpoint error 2e-3) are enough for the sample statistics and tabulate fast
    let mut cos = RandomProfile::new('C', 20.0, 3, 500).unwrap();
    cos.tabulate(600.0).unwrap();
    let fft = fft_profile('C', 2.0, 3, 600.0);
    assert!((fft.variance_m2() / want - 1.0).abs() < 1e-12);
    for p in [&cos, &fft] {
        let var = (0..60_000)
            .map(|k| p.value_rate(k as f64 * 0.01).0.powi(2))
            .sum::<f64>()
            / 60_000.0;
        assert!(
            (var / want - 1.0).abs() < 0.2,
            "{:?}: {var} vs {want}",
            p.synthesis
        );
    }
    // seeds: the same seed is the same road, another seed another
    let a = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=3").unwrap();
    let b = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=3").unwrap();
    let c = RoadSignal::parse("iso8608:class=C,speed_m_s=20,seed=4").unwrap();
    assert_eq!(a.value(1.234), b.value(1.234));
    assert_ne!(a.value(1.234), c.value(1.234));
    assert!(matches!(&a, RoadSignal::Random(p) if p.synthesis == Synthesis::Fft));
    let old = RoadSignal::parse("iso8608:class=C,waves=300").unwrap();
    assert!(
        matches!(&old, RoadSignal::Random(p) if p.synthesis == Synthesis::Cosines { waves: 300 })
    );
    for (spec, want) in [
        (
            "iso8608:synthesis=fft,waves=300",
            "goes with synthesis=cosines",
        ),
        ("iso8608:synthesis=wavelet", "must be fft or cosines"),
        ("iso8608:waviness=7", "must be between 1 and 4"),
        ("iso8608:waves=2.5", "whole number"),
    ] {
        let e = RoadSignal::parse(spec).unwrap_err().to_string();
        assert!(e.contains(want), "{spec}: {e}");
    }
}

#[test]
fn the_delayed_rear_reads_the_front_realisation() {
    let mut front = RoadSignal::parse("iso8608:class=D,speed_m_s=15,seed=9").unwrap();
    front.prepare(20.0).unwrap();
    let delay_s = 2.74 / 15.0;
    let rear = RoadSignal::Delayed {
        road: Box::new(front.clone()),
        delay_s,
    };
    for k in 0..2000 {
        let t = 0.01 * k as f64;
        assert_eq!(rear.value_rate(t), front.value_rate(t - delay_s));
    }
    // before the delay the rear reads the end of the periodic realisation: no jump, no zero
    let RoadSignal::Random(p) = &front else {
        unreachable!()
    };
    let period_s = p.period_m().unwrap() / 15.0;
    let (x, _) = rear.value_rate(0.0);
    assert!((x - front.value(period_s - delay_s)).abs() < 1e-12);
    assert!(x != 0.0);
}

#[test]
fn the_second_track_keeps_its_spectrum_and_has_the_stated_coherence() {
    let left = fft_profile('C', 2.0, 11, 400.0);
    let full = left.other_track(Coherence::Full, 1.5).unwrap();
    let none = left.other_track(Coherence::None, 1.5).unwrap();
    let iso = left.other_track(Coherence::Isotropic, 1.5).unwrap();
    for t in [0.5, 7.0, 33.3] {
        assert_eq!(full.value_rate(t), left.value_rate(t));
    }
    let lines: Vec<_> = left.lines().collect();
    for other in [&none, &iso] {
        // every line keeps its amplitude: each track's own spectrum is exact
        for ((_, a, _), (_, b, _)) in lines.iter().zip(other.lines()) {
            assert_eq!(*a, b);
        }
        assert!((other.variance_m2() / left.variance_m2() - 1.0).abs() < 1e-14);
    }
    // E[cos δ] = ρ: averaged over bands of lines, the phase agreement follows the model
    // (statistical: ±4/√count)
    let mean_cos = |other: &RandomProfile, band: (f64, f64)| {
        let v: Vec<f64> = lines
            .iter()
            .zip(other.lines())
            .filter(|((n, _, _), _)| *n >= band.0 && *n < band.1)
            .map(|((_, _, p), (_, _, q))| (q - p).cos())
            .collect();
        (v.iter().sum::<f64>() / v.len() as f64, v.len())
    };
    let (m, count) = mean_cos(&none, (0.011, 2.83));
    assert!(
        m.abs() < 4.0 / (count as f64).sqrt(),
        "none: {m} over {count}"
    );
    for band in [(0.011, 0.05), (0.2, 0.4), (1.0, 2.83)] {
        let (m, count) = mean_cos(&iso, band);
        let centre = 0.5 * (band.0 + band.1);
        let rho = Coherence::Isotropic.at(centre, 1.5);
        let spread =
            (Coherence::Isotropic.at(band.0, 1.5) - Coherence::Isotropic.at(band.1, 1.5)).abs();
        assert!(
            (m - rho).abs() < 4.0 / (count as f64).sqrt() + spread,
            "{band:?}: {m} vs ρ {rho} over {count}"
        );
    }
    // Robson's isotropic coherence 2πnb·K₁(2πnb): 1 for long waves, x K₁(x) at x = 1 is
    // 0.601907230197235 (K₁(1), Abramowitz & Stegun table 9.8), falling to 0 for short waves
    let x_is_one = 1.0 / (TAU * 1.5);
    assert!((Coherence::Isotropic.at(x_is_one, 1.5) - 0.601_907_230_197_235).abs() < 1e-12);
    assert!(Coherence::Isotropic.at(1e-6, 1.5) > 0.9999);
    assert!(Coherence::Isotropic.at(2.8, 1.5) < 1e-9);
    // isotropy is a w = 2 model here, and the width is checked
    let w25 = fft_profile('C', 2.5, 1, 10.0);
    assert!(w25.other_track(Coherence::Isotropic, 1.5).is_err());
    assert!(left.other_track(Coherence::Full, -1.0).is_err());
    assert!(full.other_track(Coherence::Full, 1.0).is_err());
    assert!(Coherence::parse("robson")
        .unwrap_err()
        .to_string()
        .contains("isotropic"));
}

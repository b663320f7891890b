//! The report's plots and page have the structure a reader relies on: six panels, three
//! labelled series each, titles and axis labels with units, every panel inlined in the HTML.

use ridelab::plot::{render_svg, LineChart, Series};
use ridelab::Model;
use ridelab_studies::render_coupling_report;

use crate::common::svg_texts;

#[test]
fn six_panels_with_three_labelled_series() {
    let (_, files) = render_coupling_report(&Model::zhang2016()).unwrap();
    let svgs: Vec<_> = files
        .iter()
        .filter(|(n, _)| n.starts_with("fig7") && n.ends_with(".svg"))
        .collect();
    assert_eq!(svgs.len(), 6);
    let palette = ["#1F77B4", "#D62728", "#2CA02C"];
    for (name, bytes) in &svgs {
        let svg = std::str::from_utf8(bytes).unwrap();
        assert!(
            svg.starts_with("<svg"),
            "{name}: inline-able SVG (no XML prolog)"
        );
        let t = svg_texts(svg);
        for label in [
            "coupled (eqs. 2-5)",
            "dual damper, g = K_c (eqs. 16, 19)",
            "ideal decoupled (eq. 18)",
            "frequency [Hz]",
        ] {
            assert!(
                t.iter().any(|x| x == label),
                "{name}: missing text '{label}' in {t:?}"
            );
        }
        assert!(t.iter().any(|x| x.starts_with("Fig. 7(")), "{name}: title");
        assert!(
            t.iter()
                .any(|x| x.contains("[-]") || x.contains("[rad/s²]")),
            "{name}: y label with unit"
        );
        assert!(t.iter().any(|x| x == "20"), "{name}: x axis reaches 20 Hz");
        for color in palette {
            let n = svg
                .matches(&format!(
                    "<polyline fill=\"none\" opacity=\"1\" stroke=\"{color}\""
                ))
                .count();
            assert!(
                n >= 2,
                "{name}: series {color} drawn and in the legend ({n} polylines)"
            );
        }
        if name.contains("rms_a_phi") {
            assert!(
                t.iter().any(|x| x.contains("X = 2.5 cm")),
                "RMS panel states the amplitude"
            );
        }
    }
    let html =
        std::str::from_utf8(&files.iter().find(|(n, _)| n == "index.html").unwrap().1).unwrap();
    assert_eq!(
        html.matches("<svg").count(),
        6 + 3 + 1 + 2 + 4,
        "all panels, mode shapes, the pole-zero map, the two PSDs and the 4 time figures inlined"
    );
    // the only links are the table of contents' links into the page itself
    assert!(
        !html.contains("src=\"")
            && html.matches("href=\"").count() == html.matches("href=\"#").count(),
        "self-contained: no external references"
    );
    assert!(html.contains("<nav class=\"toc\""), "a table of contents");
    for w in [
        "113.1971 kg m",
        "0.7126",
        "<table>",
        "Findings",
        "not</strong> motionless",
        "<h2 id=\"modes\">Modes</h2>",
        "body_pitch",
        "pitch centre",
        "<h2 id=\"ride-on-iso-8608-roads\">Ride on ISO 8608 roads</h2>",
        "not uncomfortable",
    ] {
        assert!(html.contains(w), "index.html lacks '{w}'");
    }
}

#[test]
fn non_finite_points_are_refused_not_drawn() {
    let chart = LineChart {
        title: "t".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![Series {
            label: "s".into(),
            points: vec![(0.0, 1.0), (1.0, f64::NAN)],
            ..Series::default()
        }],
        size_px: (300, 200),
        y_from_zero: true,
        ..LineChart::default()
    };
    let err = render_svg(&chart).unwrap_err().to_string();
    assert!(err.contains("non-finite"), "{err}");
}

#[test]
fn mode_shape_and_pole_zero_plots() {
    let (_, files) = render_coupling_report(&Model::zhang2016()).unwrap();
    let get = |n: &str| {
        std::str::from_utf8(&files.iter().find(|(f, _)| f == n).unwrap().1)
            .unwrap()
            .to_string()
    };
    for d in ["coupled", "dual_damper", "ideal_decoupled"] {
        let svg = get(&format!("modes_{d}.svg"));
        let t = svg_texts(&svg);
        let kinds: &[&str] = match d {
            "ideal_decoupled" => &[
                "rear end bounce",
                "front end bounce",
                "front wheel hop",
                "rear wheel hop",
            ],
            _ => &[
                "body bounce",
                "body pitch",
                "wheel hop in phase",
                "wheel hop anti phase",
            ],
        };
        for kind in kinds {
            assert!(
                t.iter().any(|x| x.starts_with(kind)),
                "modes_{d}.svg: a panel per mode ({kind}) in {t:?}"
            );
        }
        assert!(
            t.iter().filter(|x| x.starts_with("node")).count() == 2,
            "modes_{d}.svg: pitch centres of both body modes"
        );
        assert_eq!(
            svg.matches("<circle").count(),
            4 * 4,
            "two wheels at rest and displaced per mode"
        );
    }
    let pz = get("pole_zero_map.svg");
    let t = svg_texts(&pz);
    for d in ["coupled", "dual_damper", "ideal_decoupled"] {
        assert!(t.iter().any(|x| x == &format!("{d} poles (×)")), "{t:?}");
    }
    assert!(t.iter().any(|x| x == "Re s [rad/s]"));
}

/// A report of another half car says what that car does and nothing the paper does: no figure
/// numbers of the paper, no verdicts on its claims; the paper's own car gets both.
#[test]
fn a_report_for_another_model_speaks_of_that_model() {
    let (_, files) = render_coupling_report(&Model::thuan()).unwrap();
    let text =
        |n: &str| String::from_utf8(files.iter().find(|(f, _)| f == n).unwrap().1.clone()).unwrap();
    for name in ["summary.md", "index.html"] {
        let t = text(name);
        for phrase in [
            "the paper",
            "Fig. 7(",
            "Figs. 6, 8",
            "(Fig. 8)",
            "(Fig. 11)",
            "Zhang Fig.",
        ] {
            assert!(
                !t.contains(phrase),
                "{name} of another model says '{phrase}'"
            );
        }
        assert!(
            t.contains("applied to this model") || name == "index.html",
            "{name}"
        );
    }
    assert!(
        !text("fig7a_t_g.svg").contains("Fig. 7("),
        "panel titled by what it shows"
    );
    let (_, zhang) = render_coupling_report(&Model::zhang2016()).unwrap();
    let md = String::from_utf8(
        zhang
            .iter()
            .find(|(f, _)| f == "summary.md")
            .unwrap()
            .1
            .clone(),
    )
    .unwrap();
    assert!(
        md.contains("the paper's Figs. 7(d) and 7(f) show"),
        "the paper's car is compared with it"
    );
}

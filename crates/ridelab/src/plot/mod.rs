//! SVG plots drawn from analysis results (plain data in, SVG text out). Writing files is the
//! report's job; computing what is drawn is the analysis layer's.
//!
//! Pattern: a plot function takes a result struct, builds a [`LineChart`] (titles with units,
//! one labelled series per design) and renders it with [`render_svg`]; ticks come from
//! [`axis`], the legend's place from [`legend`].

pub mod axis;
pub mod bode;
pub(crate) mod figure_data;
pub mod legend;
pub mod line_chart;
pub mod mode_shape;
pub mod plan_view;
pub mod pole_zero;
pub mod scatter;
pub mod time_series;
pub mod transmissibility;
pub mod units;

pub use line_chart::{
    draw_chart, render_chart, render_figure, render_stacked_svg, render_svg, Annotation, LineChart,
    Mark, PanelLayout, Rendered, Series,
};

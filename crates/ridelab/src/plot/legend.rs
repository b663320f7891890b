//! Where a legend goes: the first of matplotlib's `loc="best"` candidates whose box covers no
//! plotted point, else outside the plot area. Pure geometry in pixels; drawing is
//! `plot::line_chart`'s.

/// An axis-aligned box in pixels (y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge.
    pub x1: f64,
    /// Bottom edge.
    pub y1: f64,
}

impl Rect {
    /// The box grown by `d` on every side.
    pub fn inflate(&self, d: f64) -> Rect {
        Rect {
            x0: self.x0 - d,
            y0: self.y0 - d,
            x1: self.x1 + d,
            y1: self.y1 + d,
        }
    }

    /// Whether (x, y) lies inside (edges included).
    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// Whether the segment a–b passes through the box (Liang–Barsky clipping).
    pub fn meets_segment(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let mut t0: f64 = 0.0;
        let mut t1: f64 = 1.0;
        for (p, q) in [
            (-dx, a.0 - self.x0),
            (dx, self.x1 - a.0),
            (-dy, a.1 - self.y0),
            (dy, self.y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }

    /// Whether any segment of the polyline passes through the box.
    pub fn meets_polyline(&self, pts: &[(f64, f64)]) -> bool {
        match pts {
            [] => false,
            [p] => self.contains(*p),
            _ => pts.windows(2).any(|w| self.meets_segment(w[0], w[1])),
        }
    }
}

/// What is drawn in the plot area, in pixels: curves (polylines) and markers (centre, radius).
#[derive(Debug, Clone, Default)]
pub struct Drawn {
    /// Polylines.
    pub curves: Vec<Vec<(f64, f64)>>,
    /// Markers: centre and radius.
    pub markers: Vec<((f64, f64), f64)>,
}

impl Drawn {
    /// Whether anything drawn touches the box.
    pub fn meets(&self, r: &Rect) -> bool {
        self.curves.iter().any(|c| r.meets_polyline(c))
            || self
                .markers
                .iter()
                .any(|(c, rad)| r.inflate(*rad).contains(*c))
    }
}

/// The legend box of size (w, h) inside `plot`, at the first free candidate: upper right, upper
/// left, lower left, lower right, right, left, lower centre, upper centre, centre (matplotlib's
/// order); `None` when every candidate covers data (the caller puts it outside).
pub fn place_inside(plot: &Rect, (w, h): (f64, f64), drawn: &Drawn, inset: f64) -> Option<Rect> {
    let (l, r) = (plot.x0 + inset, plot.x1 - inset - w);
    let (t, b) = (plot.y0 + inset, plot.y1 - inset - h);
    if r < l || b < t {
        return None;
    }
    let (cx, cy) = (0.5 * (l + r), 0.5 * (t + b));
    [
        (r, t),
        (l, t),
        (l, b),
        (r, b),
        (r, cy),
        (l, cy),
        (cx, b),
        (cx, t),
        (cx, cy),
    ]
    .into_iter()
    .map(|(x, y)| Rect {
        x0: x,
        y0: y,
        x1: x + w,
        y1: y + h,
    })
    // A 3 px clearance so that a curve grazing the frame still reads as outside it.
    .find(|rect| !drawn.meets(&rect.inflate(3.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_through_and_past_a_box() {
        let r = Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 10.0,
            y1: 10.0,
        };
        assert!(r.meets_segment((-5.0, 5.0), (15.0, 5.0)));
        assert!(!r.meets_segment((-5.0, 11.0), (15.0, 11.0)));
        assert!(r.meets_segment((-5.0, -5.0), (15.0, 15.0)));
        assert!(!r.meets_segment((11.0, -5.0), (30.0, 5.0)));
    }

    #[test]
    fn the_first_free_corner_wins() {
        let plot = Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 100.0,
            y1: 100.0,
        };
        // A curve along the top edge: upper corners taken, lower left is free.
        let drawn = Drawn {
            curves: vec![vec![(0.0, 5.0), (100.0, 5.0)]],
            markers: vec![],
        };
        let r = place_inside(&plot, (30.0, 20.0), &drawn, 4.0).unwrap();
        assert_eq!((r.x0, r.y1), (4.0, 96.0));
        // A diagonal plus both horizontals: nothing is free.
        let drawn = Drawn {
            curves: vec![
                vec![(0.0, 0.0), (100.0, 100.0)],
                vec![(0.0, 100.0), (100.0, 0.0)],
                vec![(0.0, 50.0), (100.0, 50.0)],
                vec![(50.0, 0.0), (50.0, 100.0)],
            ],
            markers: vec![],
        };
        assert!(place_inside(&plot, (30.0, 20.0), &drawn, 4.0).is_none());
    }
}

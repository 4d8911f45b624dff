//! A small hand-written SVG writer: fixed-decimal numbers (so the same figure is the same
//! bytes), escaping, axes with "nice" ticks, colour scales. No fonts are embedded: text uses the
//! viewer's sans-serif.

use std::fmt::Write;

/// `x` with one decimal, never `-0.0` (pixel coordinates).
pub fn f1(x: f64) -> String {
    let s = format!("{x:.1}");
    if s == "-0.0" { "0.0".into() } else { s }
}

/// `x` with `d` decimals, never a negative zero (tick labels, data attributes).
pub fn fd(x: f64, d: usize) -> String {
    let s = format!("{x:.d$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A physical value in the report's text: four significant digits, fixed notation for
/// magnitudes in [1e-3, 1e6), scientific otherwise (the same rule as the other reports).
pub fn num(x: f64) -> String {
    sortie_checker::render::fmt_num(x)
}

/// XML text/attribute escaping.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => o.push('?'),
            c => o.push(c),
        }
    }
    o
}

/// One standalone SVG document under construction.
#[derive(Debug)]
pub struct Svg {
    pub w: f64,
    pub h: f64,
    pub body: String,
}

impl Svg {
    pub fn new(w: f64, h: f64) -> Svg {
        Svg {
            w,
            h,
            body: String::new(),
        }
    }
    /// The document: `id` names it in the page, `label` is its accessible title.
    pub fn finish(self, id: &str, label: &str) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"{}\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" font-family=\"DejaVu Sans, Arial, sans-serif\" font-size=\"11\">\n<title>{}</title>\n<rect width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>\n{}</svg>\n",
            esc(id),
            f1(self.w),
            f1(self.h),
            f1(self.w),
            f1(self.h),
            esc(label),
            f1(self.w),
            f1(self.h),
            self.body
        )
    }
    pub fn text(&mut self, x: f64, y: f64, anchor: &str, extra: &str, s: &str) {
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"{anchor}\"{extra}>{}</text>",
            f1(x),
            f1(y),
            esc(s)
        );
    }
    pub fn line(&mut self, a: (f64, f64), b: (f64, f64), stroke: &str, extra: &str) {
        let _ = writeln!(
            self.body,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{stroke}\"{extra}/>",
            f1(a.0),
            f1(a.1),
            f1(b.0),
            f1(b.1)
        );
    }
    pub fn circle(&mut self, c: (f64, f64), r: f64, extra: &str) {
        let _ = writeln!(
            self.body,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"{extra}/>",
            f1(c.0),
            f1(c.1),
            f1(r)
        );
    }
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, extra: &str) {
        let _ = writeln!(
            self.body,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{extra}/>",
            f1(x),
            f1(y),
            f1(w),
            f1(h)
        );
    }
    pub fn polyline(&mut self, pts: &[(f64, f64)], stroke: &str, extra: &str) {
        if pts.is_empty() {
            return;
        }
        let _ = writeln!(
            self.body,
            "<polyline fill=\"none\" stroke=\"{stroke}\"{extra} points=\"{}\"/>",
            points(pts)
        );
    }
}

/// `x,y x,y …` with one decimal.
pub fn points(pts: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(pts.len() * 12);
    for (k, p) in pts.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{},{}", f1(p.0), f1(p.1));
    }
    s
}

/// Ticks of a linear axis over [lo, hi]: a 1–2–5 step giving about `n` intervals, and the
/// number of decimals its labels need.
pub fn ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, usize) {
    let span = (hi - lo).abs();
    if !(span > 0.0 && span.is_finite()) {
        return (vec![lo], 0);
    }
    let raw = span / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let decimals = (-(step.log10().floor())).max(0.0) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|k| k as f64 * step).collect(), decimals)
}

/// A rectangular plot area in pixels and the data ranges it shows.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    pub left: f64,
    pub top: f64,
    pub width: f64,
    pub height: f64,
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Frame {
    pub fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x.0) / (self.x.1 - self.x.0) * self.width
    }
    pub fn py(&self, y: f64) -> f64 {
        self.top + self.height - (y - self.y.0) / (self.y.1 - self.y.0) * self.height
    }
    pub fn p(&self, x: f64, y: f64) -> (f64, f64) {
        (self.px(x), self.py(y))
    }
    /// Axes, ticks, grid lines and titles; `xscale`/`yscale` divide the data for the labels
    /// (e.g. 1000 to label metres in km).
    pub fn axes(&self, svg: &mut Svg, xtitle: &str, ytitle: &str, xscale: f64, yscale: f64) {
        let (xt, xd) = ticks(self.x.0 / xscale, self.x.1 / xscale, 8);
        let (yt, yd) = ticks(self.y.0 / yscale, self.y.1 / yscale, 5);
        let bottom = self.top + self.height;
        for t in &xt {
            let x = self.px(t * xscale);
            svg.line((x, self.top), (x, bottom), "#e4e4e4", " stroke-width=\"1\"");
            svg.line((x, bottom), (x, bottom + 4.0), "#333333", "");
            svg.text(x, bottom + 15.0, "middle", "", &fd(*t, xd));
        }
        for t in &yt {
            let y = self.py(t * yscale);
            svg.line(
                (self.left, y),
                (self.left + self.width, y),
                "#e4e4e4",
                " stroke-width=\"1\"",
            );
            svg.line((self.left - 4.0, y), (self.left, y), "#333333", "");
            svg.text(self.left - 6.0, y + 4.0, "end", "", &fd(*t, yd));
        }
        svg.text(
            self.left + self.width / 2.0,
            bottom + 30.0,
            "middle",
            "",
            xtitle,
        );
        let _ = writeln!(
            svg.body,
            "<text x=\"0\" y=\"0\" text-anchor=\"middle\" transform=\"translate({},{}) rotate(-90)\">{}</text>",
            f1(self.left - 44.0),
            f1(self.top + self.height / 2.0),
            esc(ytitle)
        );
    }
    /// The frame's border (drawn last, over the data).
    pub fn border(&self, svg: &mut Svg, stroke: &str, width: f64) {
        svg.rect(
            self.left,
            self.top,
            self.width,
            self.height,
            &format!(
                " fill=\"none\" stroke=\"{stroke}\" stroke-width=\"{}\" shape-rendering=\"crispEdges\"",
                f1(width)
            ),
        );
    }
    /// A clip path for this frame, returning the `clip-path` attribute text.
    pub fn clip(&self, svg: &mut Svg, id: &str) -> String {
        let _ = writeln!(
            svg.body,
            "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>",
            f1(self.left),
            f1(self.top),
            f1(self.width),
            f1(self.height)
        );
        format!(" clip-path=\"url(#{id})\"")
    }
}

/// Entity colours (Tableau 10), vehicles first then targets, by index.
pub const COLOURS: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
    "#17becf", "#d62728",
];

/// The heat map's bins: colour k covers log10(f / fr) in [EDGES[k], EDGES[k+1]); below the first
/// edge the map is left white. YlOrRd, 8 classes.
pub const HEAT: [&str; 8] = [
    "#ffffcc", "#ffeda0", "#fed976", "#feb24c", "#fd8d3c", "#fc4e2a", "#e31a1c", "#b10026",
];
pub const HEAT_EDGES: [f64; 9] = [-3.0, -2.5, -2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0];

/// The bin of a value relative to `fr` (`None`: below the first edge).
pub fn heat_bin(f: f64, fr: f64) -> Option<usize> {
    if !(f > 0.0 && fr > 0.0) {
        return None;
    }
    let r = (f / fr).log10();
    if r < HEAT_EDGES[0] {
        return None;
    }
    Some(
        HEAT_EDGES[1..]
            .iter()
            .position(|e| r < *e)
            .unwrap_or(HEAT.len() - 1),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_one_two_five_steps_inside_the_range() {
        let (t, d) = ticks(-15.0, 15.0, 8);
        assert_eq!(t, vec![-15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0]);
        assert_eq!(d, 0);
        let (t, d) = ticks(0.0, 0.031, 5);
        assert_eq!(d, 2); // 0.01 steps need two decimals
        assert!(t.iter().all(|x| (0.0..=0.031).contains(x)));
        assert_eq!(t.len(), 4); // 0, 0.01, 0.02, 0.03
    }

    #[test]
    fn fixed_numbers_never_print_a_negative_zero() {
        assert_eq!(f1(-0.04), "0.0");
        assert_eq!(fd(-0.0004, 2), "0.00");
        assert_eq!(fd(-1.5, 1), "-1.5");
    }

    #[test]
    fn heat_bins_follow_the_edges() {
        assert_eq!(heat_bin(1e-4, 1.0), None);
        assert_eq!(heat_bin(1.0, 1.0), Some(6)); // f = fr opens the first A3 bin
        assert_eq!(heat_bin(0.99, 1.0), Some(5));
        assert_eq!(heat_bin(100.0, 1.0), Some(7));
    }
}

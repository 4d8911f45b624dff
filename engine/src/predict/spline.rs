//! Cubic interpolating splines (C², hand-written, DEPENDENCIES.md): natural (S'' = 0 at both
//! ends) or clamped (given end slopes). The [B] §2.4 expected trajectory μ_x, μ_y, μ_z(t) is a
//! clamped spline with zero end slopes: the vehicle starts and ends at rest (the
//! accelerate/decelerate timing of §1.10.4 has zero speed at both ends).
//!
//! Solved for the knot second derivatives M_i with the Thomas algorithm on the usual
//! tridiagonal system `h_{i−1} M_{i−1} + 2(h_{i−1} + h_i) M_i + h_i M_{i+1} = 6(δ_i − δ_{i−1})`.

/// End conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ends {
    Natural,
    /// First derivatives at the first and last knot.
    Clamped(f64, f64),
}

/// A cubic spline through `(t_i, y_i)`, `t` strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Spline {
    t: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl Spline {
    /// `None` unless there are ≥ 2 knots with strictly increasing, finite `t`.
    pub fn new(t: &[f64], y: &[f64], ends: Ends) -> Option<Spline> {
        let n = t.len();
        if n < 2
            || y.len() != n
            || t.windows(2).any(|w| !(w[1] > w[0]))
            || t.iter().chain(y).any(|v| !v.is_finite())
        {
            return None;
        }
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        // Tridiagonal a_i M_{i−1} + b_i M_i + c_i M_{i+1} = r_i.
        let (mut a, mut b, mut c, mut r) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 1..n - 1 {
            a[i] = h[i - 1];
            b[i] = 2.0 * (h[i - 1] + h[i]);
            c[i] = h[i];
            r[i] = 6.0 * (d[i] - d[i - 1]);
        }
        match ends {
            Ends::Natural => {
                b[0] = 1.0;
                b[n - 1] = 1.0;
            }
            Ends::Clamped(s0, s1) => {
                b[0] = 2.0 * h[0];
                c[0] = h[0];
                r[0] = 6.0 * (d[0] - s0);
                a[n - 1] = h[n - 2];
                b[n - 1] = 2.0 * h[n - 2];
                r[n - 1] = 6.0 * (s1 - d[n - 2]);
            }
        }
        // Thomas algorithm (diagonally dominant: stable without pivoting).
        for i in 1..n {
            let w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            r[i] -= w * r[i - 1];
        }
        let mut m = vec![0.0; n];
        m[n - 1] = r[n - 1] / b[n - 1];
        for i in (0..n - 1).rev() {
            m[i] = (r[i] - c[i] * m[i + 1]) / b[i];
        }
        Some(Spline {
            t: t.to_vec(),
            y: y.to_vec(),
            m,
        })
    }

    fn interval(&self, x: f64) -> usize {
        let n = self.t.len();
        match self.t.partition_point(|&v| v <= x) {
            0 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        }
    }

    /// Value, first and second derivative at `x` (the end cubics extend beyond the knots).
    pub fn eval3(&self, x: f64) -> [f64; 3] {
        self.eval3_piece(self.interval(x), x)
    }

    /// Value, first and second derivative of the cubic of interval `i` (`[t_i, t_{i+1}]`) at `x`.
    pub fn eval3_piece(&self, i: usize, x: f64) -> [f64; 3] {
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = ((self.t[i + 1] - x) / h, (x - self.t[i]) / h);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let (y0, y1) = (self.y[i], self.y[i + 1]);
        let v = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let d1 = (y1 - y0) / h + (-(3.0 * a * a - 1.0) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        let d2 = a * m0 + b * m1;
        [v, d1, d2]
    }

    pub fn eval(&self, x: f64) -> f64 {
        self.eval3(x)[0]
    }

    pub fn knots(&self) -> &[f64] {
        &self.t
    }
}

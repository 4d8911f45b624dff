//! Laplacian smoothing of the A* path ([B] §2.2, §1.10.3) and the altitude re-check after it.

/// `p_i(t+1) = p_i(t) + α [p_{i−1}(t) + p_{i+1}(t) − 2 p_i(t)]`, i = 1 … N−2, endpoints fixed,
/// `iterations` Jacobi sweeps (every point updated from the previous sweep's values).
pub fn laplacian(path: &[[f64; 3]], alpha: f64, iterations: u32) -> Vec<[f64; 3]> {
    let mut cur = path.to_vec();
    if cur.len() < 3 {
        return cur;
    }
    let mut next = cur.clone();
    for _ in 0..iterations {
        for i in 1..cur.len() - 1 {
            for c in 0..3 {
                next[i][c] = cur[i][c] + alpha * (cur[i - 1][c] + cur[i + 1][c] - 2.0 * cur[i][c]);
            }
        }
        std::mem::swap(&mut cur, &mut next);
    }
    cur
}

/// The "subsequent altitude safety adjustment" of §2.2 (not detailed by [B]): every interior
/// point outside the buffers is raised to at least the terrain under it plus the clearance.
/// `floor_at(x, y)` gives `Z(x, y) + H_clearance`, or `None` inside a buffer. Returns how many
/// points were raised.
pub fn enforce_clearance(
    path: &mut [[f64; 3]],
    floor_at: impl Fn(f64, f64) -> Option<f64>,
) -> usize {
    let n = path.len();
    let mut raised = 0;
    for p in path.iter_mut().take(n.saturating_sub(1)).skip(1) {
        if let Some(f) = floor_at(p[0], p[1])
            && p[2] < f
        {
            p[2] = f;
            raised += 1;
        }
    }
    raised
}

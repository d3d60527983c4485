//! Adaptive refinement of a map over a grid, as marching squares / cubes
//! locate a boundary: the points of a coarse grid (every `step`-th index
//! along each axis, and the last) first, then, round by round, every cell
//! whose evaluated points do not all fall in the same class is bisected along
//! each of its axes, and the corners of its sub-cells are evaluated, until no
//! cell can be split (its sides one grid step) or every cell agrees. The
//! points never evaluated lie in cells whose evaluated points (corners, and
//! any point of their faces a neighbour's refinement evaluated) all agree:
//! they take that class, their values interpolated from the cell's corners.
//!
//! What can differ from the full grid: a region that crosses no evaluated
//! point of a cell (smaller than a coarse cell, `step` grid steps on a side,
//! and lying between its corners) is not seen. The caller evaluates each point
//! as on the full grid, but may start its solve elsewhere (`nearest`: the
//! stability map's warm starts), which can reach another solution where there
//! are several.

use crate::error::{Error, Result};

/// A cell of the grid: the box of indices `lo[k] ..= hi[k]` along each axis.
#[derive(Clone, Debug)]
struct Cell {
    lo: Vec<usize>,
    hi: Vec<usize>,
}

impl Cell {
    fn splittable(&self) -> bool {
        self.lo.iter().zip(&self.hi).any(|(l, h)| h - l > 1)
    }

    /// The flat indices of the closed cell's points.
    fn points<'a>(&'a self, strides: &'a [usize]) -> impl Iterator<Item = usize> + 'a {
        let d = self.lo.len();
        let count: usize = self.lo.iter().zip(&self.hi).map(|(l, h)| h - l + 1).product();
        (0..count).map(move |mut c| {
            let mut flat = 0;
            for k in (0..d).rev() {
                let side = self.hi[k] - self.lo[k] + 1;
                flat += (self.lo[k] + c % side) * strides[k];
                c /= side;
            }
            flat
        })
    }

    /// The flat indices of the corners (repeated along an axis of one point).
    fn corners<'a>(&'a self, strides: &'a [usize]) -> impl Iterator<Item = usize> + 'a {
        let d = self.lo.len();
        (0..1usize << d).map(move |bits| (0..d).map(|k| if bits >> k & 1 == 1 { self.hi[k] } else { self.lo[k] } * strides[k]).sum())
    }

    /// The sub-cells of a bisection along every axis longer than one step.
    fn split(&self) -> Vec<Cell> {
        let mut out = vec![Cell { lo: Vec::new(), hi: Vec::new() }];
        for (&l, &h) in self.lo.iter().zip(&self.hi) {
            let halves: Vec<(usize, usize)> = if h - l > 1 { vec![(l, (l + h) / 2), ((l + h) / 2, h)] } else { vec![(l, h)] };
            out = out
                .into_iter()
                .flat_map(|c| {
                    halves.iter().map(move |&(a, b)| {
                        let mut c = c.clone();
                        c.lo.push(a);
                        c.hi.push(b);
                        c
                    })
                })
                .collect();
        }
        out
    }
}

/// Which points a refinement evaluated, and where the others take their values from.
#[derive(Clone, Debug)]
pub(crate) struct Refinement {
    /// True at the points evaluated (as on the full grid).
    pub evaluated: Vec<bool>,
    /// Per point not evaluated, the index in `cells` of the agreeing cell it is filled from.
    source: Vec<u32>,
    cells: Vec<Cell>,
    strides: Vec<usize>,
}

impl Refinement {
    /// A point not evaluated: the flat indices of its cell's corners and their multilinear
    /// weights in the axes' coordinates (summing to 1); None for an evaluated point.
    pub fn weights(&self, axes: &[Vec<f64>], flat: usize) -> Option<Vec<(usize, f64)>> {
        if self.evaluated[flat] {
            return None;
        }
        let cell = &self.cells[self.source[flat] as usize];
        let d = cell.lo.len();
        let mut t = vec![0.0; d];
        let mut rest = flat;
        for k in 0..d {
            let i = rest / self.strides[k];
            rest %= self.strides[k];
            let (l, h) = (cell.lo[k], cell.hi[k]);
            t[k] = if h > l { (axes[k][i] - axes[k][l]) / (axes[k][h] - axes[k][l]) } else { 0.0 };
        }
        let mut out = Vec::with_capacity(1 << d);
        for bits in 0..1usize << d {
            // an axis of one point has a single corner along it
            if (0..d).any(|k| bits >> k & 1 == 1 && cell.hi[k] == cell.lo[k]) {
                continue;
            }
            let mut w = 1.0;
            let mut corner = 0;
            for k in 0..d {
                let upper = bits >> k & 1 == 1;
                w *= if upper { t[k] } else { 1.0 - t[k] };
                corner += if upper { cell.hi[k] } else { cell.lo[k] } * self.strides[k];
            }
            out.push((corner, w));
        }
        Some(out)
    }

    /// The value at every point: evaluated points their own, the others the
    /// interpolation of their cell's corners (`values[flat]` for each).
    pub fn fill(&self, axes: &[Vec<f64>], values: &mut [f64]) {
        for flat in 0..values.len() {
            if let Some(w) = self.weights(axes, flat) {
                values[flat] = w.iter().map(|&(c, w)| w * values[c]).sum();
            }
        }
    }

    /// The same for `width` values per point (row-major).
    pub fn fill_rows(&self, axes: &[Vec<f64>], values: &mut [f64], width: usize) {
        for flat in 0..self.evaluated.len() {
            if let Some(w) = self.weights(axes, flat) {
                for j in 0..width {
                    values[flat * width + j] = w.iter().map(|&(c, w)| w * values[c * width + j]).sum();
                }
            }
        }
    }

    /// The point's class source: an evaluated point itself, else a corner of its cell
    /// (every evaluated point of that cell has the same class).
    pub fn class_source(&self, flat: usize) -> usize {
        if self.evaluated[flat] {
            flat
        } else {
            let cell = &self.cells[self.source[flat] as usize];
            cell.corners(&self.strides).next().expect("a cell has a corner")
        }
    }
}

/// Checks a map's `refine` option: the coarse step in grid steps, >= 2.
pub(crate) fn check_step(step: usize) -> Result<()> {
    if step < 2 {
        return Err(Error::input("refine", format!("the coarse step must be at least 2 grid steps, got {step}")));
    }
    Ok(())
}

/// Refines adaptively over a grid of `shape` (row-major) from a coarse grid of every
/// `step`-th index: `evaluate(batch)` returns the class of each flat index of the batch
/// (sorted, each index once over the whole refinement); the caller keeps their values.
pub(crate) fn refine<C: Copy + Eq>(
    shape: &[usize],
    step: usize,
    mut evaluate: impl FnMut(&[usize]) -> Result<Vec<C>>,
) -> Result<Refinement> {
    check_step(step)?;
    let d = shape.len();
    let total: usize = shape.iter().product();
    let mut strides = vec![1usize; d];
    for k in (0..d.saturating_sub(1)).rev() {
        strides[k] = strides[k + 1] * shape[k + 1];
    }
    let mut class: Vec<Option<C>> = vec![None; total];
    let mut pending = vec![false; total];
    // the coarse grid: every step-th index and the last, along each axis
    let coarse: Vec<Vec<usize>> = shape
        .iter()
        .map(|&len| {
            let mut v: Vec<usize> = (0..len).step_by(step).collect();
            if *v.last().expect("non-empty axis") != len - 1 {
                v.push(len - 1);
            }
            v
        })
        .collect();
    let mut leaves = vec![Cell { lo: Vec::new(), hi: Vec::new() }];
    for c in &coarse {
        let intervals: Vec<(usize, usize)> = if c.len() == 1 { vec![(0, 0)] } else { c.windows(2).map(|w| (w[0], w[1])).collect() };
        leaves = leaves
            .into_iter()
            .flat_map(|cell| {
                intervals.iter().map(move |&(a, b)| {
                    let mut cell = cell.clone();
                    cell.lo.push(a);
                    cell.hi.push(b);
                    cell
                })
            })
            .collect();
    }
    let mut batch: Vec<usize> = Vec::new();
    for cell in &leaves {
        for p in cell.corners(&strides) {
            if !pending[p] {
                pending[p] = true;
                batch.push(p);
            }
        }
    }
    loop {
        batch.sort_unstable();
        let classes = evaluate(&batch)?;
        for (&p, c) in batch.iter().zip(classes) {
            class[p] = Some(c);
        }
        batch.clear();
        let mut next = Vec::with_capacity(leaves.len());
        for cell in leaves {
            if cell.splittable() && !uniform(&cell, &strides, &class) {
                for sub in cell.split() {
                    for p in sub.corners(&strides) {
                        if !pending[p] {
                            pending[p] = true;
                            batch.push(p);
                        }
                    }
                    next.push(sub);
                }
            } else {
                next.push(cell);
            }
        }
        leaves = next;
        // every cell was checked against every point evaluated so far (its neighbours' on
        // its faces too): no new point, no cell to split
        if batch.is_empty() {
            break;
        }
    }
    // the points never evaluated: from the smallest agreeing cell that holds them
    let volume = |c: &Cell| -> usize { c.lo.iter().zip(&c.hi).map(|(l, h)| h - l + 1).product() };
    let mut order: Vec<usize> = (0..leaves.len()).filter(|&i| leaves[i].splittable()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(volume(&leaves[i])));
    let mut source = vec![u32::MAX; total];
    let index = |i: usize| u32::try_from(i).map_err(|_| Error::input("refine", "too many cells"));
    for i in order {
        let id = index(i)?;
        for p in leaves[i].points(&strides) {
            if class[p].is_none() {
                source[p] = id;
            }
        }
    }
    let evaluated: Vec<bool> = class.iter().map(Option::is_some).collect();
    debug_assert!(evaluated.iter().zip(&source).all(|(e, s)| *e || *s != u32::MAX));
    Ok(Refinement { evaluated, source, cells: leaves, strides })
}

/// The grid point nearest to `flat` (Euclidean distance in grid steps; among equals the lowest
/// flat index) that `accept` takes, within `radius` grid steps along every axis; None if there
/// is none. A deterministic choice: it depends on `accept` alone, not on an evaluation order
/// (the adaptive map's warm starts take a point of an earlier round, complete before this one).
pub(crate) fn nearest(shape: &[usize], flat: usize, radius: usize, accept: impl Fn(usize) -> bool) -> Option<usize> {
    let d = shape.len();
    let mut centre = vec![0usize; d];
    let mut rest = flat;
    for k in (0..d).rev() {
        centre[k] = rest % shape[k];
        rest /= shape[k];
    }
    let mut best: Option<(usize, usize)> = None; // (squared distance, flat index)
    let mut offset = vec![0isize; d];
    // shells of growing Chebyshev radius r: a point of shell r is at least r away, so the
    // search stops once r^2 exceeds the best squared distance found
    for r in 1..=radius as isize {
        if best.is_some_and(|(d2, _)| (r * r) as usize > d2) {
            break;
        }
        let side = (2 * r + 1) as usize;
        'box_points: for c in 0..side.pow(d as u32) {
            let mut c = c;
            for o in offset.iter_mut().rev() {
                *o = (c % side) as isize - r;
                c /= side;
            }
            if offset.iter().all(|o| o.abs() < r) {
                continue; // inside: an earlier shell
            }
            let mut q = 0usize;
            for k in 0..d {
                let i = centre[k] as isize + offset[k];
                if i < 0 || i >= shape[k] as isize {
                    continue 'box_points;
                }
                q = q * shape[k] + i as usize;
            }
            let d2 = offset.iter().map(|o| (o * o) as usize).sum::<usize>();
            if best.is_none_or(|b| (d2, q) < b) && accept(q) {
                best = Some((d2, q));
            }
        }
    }
    best.map(|(_, q)| q)
}

/// All evaluated points of the closed cell in one class.
fn uniform<C: Copy + Eq>(cell: &Cell, strides: &[usize], class: &[Option<C>]) -> bool {
    let mut first = None;
    for p in cell.points(strides) {
        if let Some(c) = class[p] {
            match first {
                None => first = Some(c),
                Some(f) if f != c => return false,
                _ => {}
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc on a 41 x 41 grid: the refinement classifies every point as the full grid.
    #[test]
    fn disc_is_classified_as_on_the_full_grid() {
        let shape = [41usize, 41];
        let inside = |p: usize| {
            let (i, j) = ((p / 41) as f64 - 20.0, (p % 41) as f64 - 17.0);
            i * i + j * j < 12.0 * 12.0
        };
        let mut calls = 0;
        let r = refine(&shape, 8, |batch| {
            calls += batch.len();
            Ok(batch.iter().map(|&p| inside(p)).collect())
        })
        .unwrap();
        assert!(calls < 41 * 41 / 2, "{calls} evaluations of {}", 41 * 41);
        assert_eq!(calls, r.evaluated.iter().filter(|e| **e).count(), "each point evaluated once");
        for p in 0..41 * 41 {
            assert_eq!(inside(r.class_source(p)), inside(p), "point {p}");
        }
    }

    /// A region smaller than a coarse cell, between its corners, is missed (the documented limit),
    /// and found with a finer coarse step.
    #[test]
    fn a_region_inside_one_coarse_cell_is_missed() {
        let shape = [33usize, 33];
        let spot = |p: usize| (p / 33, p % 33) == (4, 4);
        let coarse = refine(&shape, 8, |b| Ok(b.iter().map(|&p| spot(p)).collect())).unwrap();
        assert!(!coarse.evaluated[4 * 33 + 4] && !spot(coarse.class_source(4 * 33 + 4)));
        let fine = refine(&shape, 4, |b| Ok(b.iter().map(|&p| spot(p)).collect())).unwrap();
        assert!(fine.evaluated[4 * 33 + 4]);
    }

    /// The nearest accepted point equals a brute-force search over the whole grid.
    #[test]
    fn nearest_equals_a_brute_force_search() {
        let shape = [7usize, 6, 5];
        let total = 7 * 6 * 5;
        let coords = |p: usize| [(p / 30) as isize, (p / 5 % 6) as isize, (p % 5) as isize];
        // an irregular set of accepted points
        let accepted = |q: usize| (q * 7919) % 13 < 3;
        for radius in [1usize, 2, 3, 7] {
            for p in 0..total {
                let found = nearest(&shape, p, radius, |q| accepted(q) && q != p);
                let brute = (0..total)
                    .filter(|&q| q != p && accepted(q))
                    .filter(|&q| coords(q).iter().zip(coords(p)).all(|(a, b)| (a - b).unsigned_abs() <= radius))
                    .min_by_key(|&q| (coords(q).iter().zip(coords(p)).map(|(a, b)| ((a - b) * (a - b)) as usize).sum::<usize>(), q));
                assert_eq!(found, brute, "point {p}, radius {radius}");
            }
        }
    }

    /// Interpolation weights are multilinear in the axes' coordinates and sum to one.
    #[test]
    fn fill_interpolates_linear_values_exactly() {
        let shape = [9usize, 5, 7];
        let axes: Vec<Vec<f64>> = shape.iter().map(|&n| (0..n).map(|i| (i as f64).powi(2) * 0.1).collect()).collect();
        let r = refine(&shape, 4, |b| Ok(vec![0u8; b.len()])).unwrap();
        let linear = |p: usize| {
            let (i, j, k) = (p / 35, p / 7 % 5, p % 7);
            1.0 + 2.0 * axes[0][i] - axes[1][j] + 0.5 * axes[2][k]
        };
        let mut v: Vec<f64> = (0..9 * 5 * 7).map(|p| if r.evaluated[p] { linear(p) } else { f64::NAN }).collect();
        r.fill(&axes, &mut v);
        for (p, x) in v.iter().enumerate() {
            assert!((x - linear(p)).abs() < 1e-12, "point {p}: {x} vs {}", linear(p));
        }
        assert!(r.evaluated.iter().filter(|e| **e).count() == 3 * 2 * 3);
        assert!(matches!(refine(&shape, 1, |b| Ok(vec![0u8; b.len()])), Err(Error::Input { .. })));
    }
}

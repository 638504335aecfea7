//! Dense cell-linked list (Hockney & Eastwood 1988; Monaghan 2005 §6) of cell size ≥ 2h over a
//! fixed box, rebuilt in O(N) by a stable counting sort.
//!
//! Particles are kept *sorted by cell* (row-major, x fastest), so the three cells of one row of
//! the 3 × 3 neighbourhood are a single contiguous index range: a neighbour query is at most three
//! slices (nine when the box is periodic in x and the query touches the seam). The grid can be
//! periodic in x; periodic images are reached with an x shift of ±L attached to each range.

/// Geometry of the cell grid.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Grid {
    /// Lower-left corner of the box [m].
    pub origin: [f64; 2],
    /// Cell edge [m] (≥ the kernel support; in x exactly L/nx when periodic).
    pub cell_size: [f64; 2],
    /// Cells in x and y.
    pub nx: usize,
    /// Cells in y.
    pub ny: usize,
    /// Period in x [m], when the box is periodic in x.
    pub periodic_length: Option<f64>,
    inv_cell: [f64; 2],
}

/// One contiguous range of sorted particle indices and the x shift of its periodic image.
#[derive(Clone, Copy, Debug, Default)]
pub struct Range {
    /// First index.
    pub start: u32,
    /// One past the last index.
    pub end: u32,
    /// Add to the neighbour's x before forming r_ij [m].
    pub shift_x: f64,
}

/// Up to nine ranges covering the 3 × 3 cell neighbourhood.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ranges {
    items: [Range; 9],
    len: usize,
}

impl Ranges {
    /// The ranges as a slice.
    #[inline(always)]
    pub fn as_slice(&self) -> &[Range] {
        &self.items[..self.len]
    }
    #[inline(always)]
    fn push(&mut self, r: Range) {
        if r.end > r.start {
            self.items[self.len] = r;
            self.len += 1;
        }
    }
}

impl Grid {
    /// A grid over `[origin, origin + extent]` with cells no smaller than `min_cell` [m]. With
    /// `periodic_x`, the x extent is the period and is split into ⌊L/min_cell⌋ ≥ 3 cells.
    pub fn new(
        origin: [f64; 2],
        extent: [f64; 2],
        min_cell: f64,
        periodic_x: bool,
    ) -> Result<Self, crate::SphError> {
        if !(min_cell > 0.0 && extent[0] > 0.0 && extent[1] > 0.0) {
            return Err(crate::SphError::Setup(format!(
                "cell grid needs a positive extent and cell size (extent {extent:?}, cell {min_cell})"
            )));
        }
        let (nx, cx) = if periodic_x {
            let nx = (extent[0] / min_cell).floor() as usize;
            if nx < 3 {
                return Err(crate::SphError::Setup(format!(
                    "periodic length {} must hold at least 3 cells of {min_cell}",
                    extent[0]
                )));
            }
            (nx, extent[0] / nx as f64)
        } else {
            let nx = ((extent[0] / min_cell).ceil() as usize).max(1);
            (nx, min_cell)
        };
        let ny = ((extent[1] / min_cell).ceil() as usize).max(1);
        Ok(Self {
            origin,
            cell_size: [cx, min_cell],
            nx,
            ny,
            periodic_length: periodic_x.then_some(extent[0]),
            inv_cell: [1.0 / cx, 1.0 / min_cell],
        })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// Cell coordinates of a point, clamped into the grid (points outside the box are found by
    /// the solver's geometric checks, not here).
    #[inline(always)]
    pub fn cell_coords(&self, p: [f64; 2]) -> (usize, usize) {
        let fx = ((p[0] - self.origin[0]) * self.inv_cell[0]).floor();
        let fy = ((p[1] - self.origin[1]) * self.inv_cell[1]).floor();
        let ix = if self.periodic_length.is_some() {
            (fx as i64).rem_euclid(self.nx as i64) as usize
        } else {
            fx.clamp(0.0, (self.nx - 1) as f64) as usize
        };
        let iy = fy.clamp(0.0, (self.ny - 1) as f64) as usize;
        (ix, iy)
    }

    /// Row-major cell index of a point.
    #[inline(always)]
    pub fn cell_index(&self, p: [f64; 2]) -> u32 {
        let (ix, iy) = self.cell_coords(p);
        (iy * self.nx + ix) as u32
    }

    /// Wrap a position into the periodic box (no-op when not periodic).
    #[inline(always)]
    pub fn wrap(&self, p: [f64; 2]) -> [f64; 2] {
        match self.periodic_length {
            Some(l) => {
                let x = self.origin[0] + (p[0] - self.origin[0]).rem_euclid(l);
                [x, p[1]]
            }
            None => p,
        }
    }

    /// Minimum-image separation a − b.
    #[inline(always)]
    pub fn separation(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        let mut dx = a[0] - b[0];
        if let Some(l) = self.periodic_length {
            if dx > 0.5 * l {
                dx -= l;
            } else if dx < -0.5 * l {
                dx += l;
            }
        }
        [dx, a[1] - b[1]]
    }
}

/// Cell start offsets of one particle set sorted by cell.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct CellList {
    /// The grid.
    pub grid: Grid,
    /// `cell_start[c]..cell_start[c + 1]` are the particles of cell c (len = cells + 1).
    pub cell_start: Vec<u32>,
    counts: Vec<u32>,
}

/// Marks a particle to be dropped by [`CellList::sort`].
pub const DROP: u32 = u32::MAX;

impl CellList {
    /// An empty list on `grid`.
    pub fn new(grid: Grid) -> Self {
        let n = grid.cells();
        Self {
            grid,
            cell_start: vec![0; n + 1],
            counts: vec![0; n],
        }
    }

    /// Stable counting sort of particles by their cell indices `cells` (one per particle; [`DROP`]
    /// removes the particle). Fills `order` with `order[new] = old` and updates `cell_start`.
    /// O(N + cells).
    pub fn sort(&mut self, cells: &[u32], order: &mut Vec<u32>) {
        self.counts.iter_mut().for_each(|c| *c = 0);
        let mut kept = 0usize;
        for &c in cells {
            if c != DROP {
                self.counts[c as usize] += 1;
                kept += 1;
            }
        }
        let mut acc = 0u32;
        for (c, count) in self.counts.iter_mut().enumerate() {
            self.cell_start[c] = acc;
            let n = *count;
            *count = acc; // becomes the write cursor
            acc += n;
        }
        let n_cells = self.counts.len();
        self.cell_start[n_cells] = acc;
        order.clear();
        order.resize(kept, 0);
        for (old, &c) in cells.iter().enumerate() {
            if c != DROP {
                let slot = &mut self.counts[c as usize];
                order[*slot as usize] = old as u32;
                *slot += 1;
            }
        }
    }

    /// The ranges of the 3 × 3 neighbourhood of cell (ix, iy).
    #[inline(always)]
    pub fn ranges(&self, ix: usize, iy: usize) -> Ranges {
        let g = &self.grid;
        let mut out = Ranges::default();
        let y0 = iy.saturating_sub(1);
        let y1 = (iy + 1).min(g.ny - 1);
        for row in y0..=y1 {
            let base = row * g.nx;
            match g.periodic_length {
                None => {
                    let c0 = ix.saturating_sub(1);
                    let c1 = (ix + 1).min(g.nx - 1);
                    out.push(Range {
                        start: self.cell_start[base + c0],
                        end: self.cell_start[base + c1 + 1],
                        shift_x: 0.0,
                    });
                }
                Some(l) => {
                    if ix >= 1 && ix + 1 < g.nx {
                        out.push(Range {
                            start: self.cell_start[base + ix - 1],
                            end: self.cell_start[base + ix + 2],
                            shift_x: 0.0,
                        });
                    } else {
                        for d in [-1i64, 0, 1] {
                            let c = ix as i64 + d;
                            let (c, shift) = if c < 0 {
                                (g.nx as i64 - 1, -l)
                            } else if c >= g.nx as i64 {
                                (0, l)
                            } else {
                                (c, 0.0)
                            };
                            let c = c as usize;
                            out.push(Range {
                                start: self.cell_start[base + c],
                                end: self.cell_start[base + c + 1],
                                shift_x: shift,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    /// Ranges around an arbitrary point.
    #[inline(always)]
    pub fn ranges_at(&self, p: [f64; 2]) -> Ranges {
        let (ix, iy) = self.grid.cell_coords(p);
        self.ranges(ix, iy)
    }
}

/// Apply a permutation `order[new] = old` to an array: `out[new] = src[old]`.
pub fn permute<T: Copy + Send + Sync>(src: &[T], order: &[u32], out: &mut Vec<T>) {
    use rayon::prelude::*;
    out.clear();
    out.par_extend(
        order
            .par_iter()
            .with_min_len(4096)
            .map(|&o| src[o as usize]),
    );
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers (SplitMix64) for tests.
    fn rng(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn check(periodic: bool) {
        let support = 0.026;
        let extent = [0.5, 0.21];
        let grid = Grid::new([0.0, 0.0], extent, support, periodic).unwrap();
        let mut seed = 7u64;
        // random particles, a third of them crowded within one support of the box edges/corners
        let mut pts = Vec::new();
        for k in 0..3000 {
            let (x, y) = match k % 3 {
                0 => (rng(&mut seed) * extent[0], rng(&mut seed) * extent[1]),
                1 => (
                    if rng(&mut seed) < 0.5 {
                        rng(&mut seed) * support
                    } else {
                        extent[0] - rng(&mut seed) * support
                    },
                    rng(&mut seed) * extent[1],
                ),
                _ => (
                    rng(&mut seed) * extent[0],
                    if rng(&mut seed) < 0.5 {
                        rng(&mut seed) * support
                    } else {
                        extent[1] - rng(&mut seed) * support
                    },
                ),
            };
            pts.push([x, y]);
        }
        let mut cl = CellList::new(grid.clone());
        let cells: Vec<u32> = pts.iter().map(|&p| grid.cell_index(p)).collect();
        let mut order = Vec::new();
        cl.sort(&cells, &mut order);
        let mut sorted = Vec::new();
        permute(&pts, &order, &mut sorted);
        // sorted by cell and stable
        for w in order.windows(2) {
            let (a, b) = (cells[w[0] as usize], cells[w[1] as usize]);
            assert!(a < b || (a == b && w[0] < w[1]));
        }
        for (i, &pi) in sorted.iter().enumerate() {
            let mut found: Vec<usize> = Vec::new();
            for r in cl.ranges_at(pi).as_slice() {
                for j in r.start as usize..r.end as usize {
                    let d = [pi[0] - (sorted[j][0] + r.shift_x), pi[1] - sorted[j][1]];
                    if j != i && d[0] * d[0] + d[1] * d[1] < support * support {
                        found.push(j);
                    }
                }
            }
            found.sort_unstable();
            let mut brute: Vec<usize> = (0..sorted.len())
                .filter(|&j| {
                    let d = grid.separation(pi, sorted[j]);
                    j != i && d[0] * d[0] + d[1] * d[1] < support * support
                })
                .collect();
            brute.sort_unstable();
            assert_eq!(found, brute, "particle {i} at {pi:?}, periodic {periodic}");
        }
    }

    #[test]
    fn neighbours_match_brute_force() {
        check(false);
    }

    #[test]
    fn neighbours_match_brute_force_periodic() {
        check(true);
    }

    #[test]
    fn drop_removes_particles() {
        let grid = Grid::new([0.0, 0.0], [1.0, 1.0], 0.3, false).unwrap();
        let mut cl = CellList::new(grid);
        let mut order = Vec::new();
        cl.sort(&[3, DROP, 0, 3, 1], &mut order);
        assert_eq!(order, vec![2, 4, 0, 3]);
        assert_eq!(cl.cell_start[4], 4);
    }
}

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
    /// Lower-left corner of the box \[m\].
    pub origin: [f64; 2],
    /// Cell edge \[m\] (≥ the kernel support; in x exactly L/nx when periodic).
    pub cell_size: [f64; 2],
    /// Cells in x and y.
    pub nx: usize,
    /// Cells in y.
    pub ny: usize,
    /// Period in x \[m\], when the box is periodic in x.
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
    /// Add to the neighbour's x before forming r_ij \[m\].
    pub shift_x: f64,
}

/// Candidates per block of [`Ranges::for_each_in_support`] (a cell holds (2h/Δx)² ≈ 6.8
/// particles at h = 1.3 Δx, a row of three cells about 20).
pub const SUPPORT_BLOCK: usize = 32;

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

    /// Calls `f(j, dx, dy, r²)` for every candidate j of the ranges with 0 < r² < `support2`,
    /// in index order, where (dx, dy) = x_i − (x_j + shift) and r² = dx² + dy².
    ///
    /// The support test is done without a branch per candidate: a block of up to
    /// [`SUPPORT_BLOCK`] candidates is compacted into a list of those inside (the write cursor
    /// advances by the test's 0 or 1), then `f` runs over the list. Only about a third of the
    /// 3 × 3 cells' candidates lie inside the support (π(2h)²/(6h)² = 0.35), and once the
    /// particles leave the initial lattice the test's outcome is unpredictable: as a branch it
    /// made the pair passes about 20 % dearer on disordered particles than on the lattice, at the
    /// same pair counts (fluid-sph/docs/benchmark.md, session 10). The order, and every floating-point operation, is that of the plain loop.
    #[inline(always)]
    pub fn for_each_in_support(
        &self,
        pos: &[[f64; 2]],
        xi: [f64; 2],
        support2: f64,
        mut f: impl FnMut(usize, f64, f64, f64),
    ) {
        let mut j_in = [0u32; SUPPORT_BLOCK];
        let mut dx_in = [0.0f64; SUPPORT_BLOCK];
        let mut dy_in = [0.0f64; SUPPORT_BLOCK];
        let mut r2_in = [0.0f64; SUPPORT_BLOCK];
        for r in self.as_slice() {
            let mut start = r.start as usize;
            let end = r.end as usize;
            while start < end {
                let stop = end.min(start + SUPPORT_BLOCK);
                let mut n = 0;
                for (j, xj) in (start..stop).zip(&pos[start..stop]) {
                    let dx = xi[0] - (xj[0] + r.shift_x);
                    let dy = xi[1] - xj[1];
                    let r2 = dx * dx + dy * dy;
                    j_in[n] = j as u32;
                    dx_in[n] = dx;
                    dy_in[n] = dy;
                    r2_in[n] = r2;
                    n += ((r2 < support2) & (r2 > 0.0)) as usize;
                }
                for q in 0..n {
                    f(j_in[q] as usize, dx_in[q], dy_in[q], r2_in[q]);
                }
                start = stop;
            }
        }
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
    /// A grid over `[origin, origin + extent]` with cells no smaller than `min_cell` \[m\]. With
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
        let fx = floor_i64((p[0] - self.origin[0]) * self.inv_cell[0]);
        let fy = floor_i64((p[1] - self.origin[1]) * self.inv_cell[1]);
        let ix = if self.periodic_length.is_some() {
            fx.rem_euclid(self.nx as i64) as usize
        } else {
            fx.clamp(0, self.nx as i64 - 1) as usize
        };
        let iy = fy.clamp(0, self.ny as i64 - 1) as usize;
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

/// ⌊x⌋ as an integer (saturating at the ends of i64; NaN gives 0), without the libm call that
/// `f64::floor` compiles to on baseline x86-64 (no SSE4.1 `roundsd`): the cell of every
/// particle is found in every step, and the call cost 10 ns per particle.
#[inline(always)]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64; // rounds toward zero
    t.saturating_sub(((t as f64) > x) as i64)
}

/// Cell start offsets of one particle set sorted by cell.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct CellList {
    /// The grid.
    pub grid: Grid,
    /// `cell_start[c]..cell_start[c + 1]` are the particles of cell c (len = cells + 1).
    pub cell_start: Vec<u32>,
    /// Scratch of [`CellList::sort`]: per-chunk histograms, then write cursors (chunk-major,
    /// chunks × cells). Not part of the state, but kept in the serialised form so that restart
    /// files of earlier versions still load.
    counts: Vec<u32>,
}

/// Below this many particles [`CellList::sort`] runs on one thread. From here on the prefix
/// sum over (cell, chunk) is short beside the histograms (10k particles in 1 600 cells at
/// D/10): at 10k the sort pass at two threads went from 177 to 141 µs (session 12).
const PARALLEL_SORT_MIN: usize = 4_096;

/// A raw pointer to the `order` array that the chunks of the parallel scatter share.
#[derive(Clone, Copy)]
struct ScatterTarget(*mut u32);
// SAFETY: the chunks write disjoint slots (see `CellList::sort`); nothing reads them meanwhile.
unsafe impl Send for ScatterTarget {}
unsafe impl Sync for ScatterTarget {}

impl ScatterTarget {
    /// The pointer (a method, so that closures capture the whole `Sync` wrapper and not the
    /// bare pointer field).
    #[inline(always)]
    fn ptr(self) -> *mut u32 {
        self.0
    }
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
    ///
    /// The particles are cut into contiguous chunks, one per rayon thread from 4 096 particles
    /// on (one chunk below): each chunk counts its own histogram, an exclusive prefix sum over
    /// (cell, chunk) in that order gives every chunk its write cursor in every cell, and the
    /// chunks scatter in parallel. A stable sort has one result, so `order` is the same for any
    /// chunk count (deterministic across thread counts).
    pub fn sort(&mut self, cells: &[u32], order: &mut Vec<u32>) {
        let chunks = if Self::sort_is_parallel(cells.len()) {
            rayon::current_num_threads()
        } else {
            1
        };
        self.sort_in_chunks(cells, order, chunks);
    }

    /// Whether [`CellList::sort`] of this many particles runs parallel loops (from
    /// 4 096 on; below, one chunk on the calling thread).
    pub fn sort_is_parallel(particles: usize) -> bool {
        particles >= PARALLEL_SORT_MIN
    }

    /// [`CellList::sort`] with the particles cut into (at most) `chunks` chunks.
    fn sort_in_chunks(&mut self, cells: &[u32], order: &mut Vec<u32>, chunks: usize) {
        use rayon::prelude::*;
        let n_cells = self.grid.cells();
        let chunk_len = cells.len().div_ceil(chunks.max(1)).max(1);
        let chunks = cells.len().div_ceil(chunk_len).max(1);
        self.counts.resize(chunks * n_cells, 0);
        // 1. one histogram per chunk
        self.counts
            .par_chunks_mut(n_cells)
            .zip(cells.par_chunks(chunk_len))
            .for_each(|(hist, part)| {
                hist.fill(0);
                for &c in part {
                    if c != DROP {
                        hist[c as usize] += 1;
                    }
                }
            });
        if cells.is_empty() {
            self.counts.fill(0); // no chunk above: no histogram was cleared
        }
        // 2. cursor[k][c] = Σ_{c' < c} Σ_k' count[k'][c'] + Σ_{k' < k} count[k'][c]
        let mut acc = 0u32;
        for c in 0..n_cells {
            self.cell_start[c] = acc;
            for k in 0..chunks {
                let slot = &mut self.counts[k * n_cells + c];
                let n = *slot;
                *slot = acc;
                acc += n;
            }
        }
        self.cell_start[n_cells] = acc;
        order.clear();
        order.resize(acc as usize, 0);
        // 3. scatter: the cursors of chunk k in cell c run over
        //    cursor[k][c] .. cursor[k][c] + count[k][c], disjoint for distinct (k, c) and
        //    together exactly 0..acc, so every slot of `order` is written once, by one chunk.
        let target = ScatterTarget(order.as_mut_ptr());
        self.counts
            .par_chunks_mut(n_cells)
            .zip(cells.par_chunks(chunk_len))
            .enumerate()
            .for_each(|(k, (cursor, part))| {
                let base = k * chunk_len;
                for (j, &c) in part.iter().enumerate() {
                    if c != DROP {
                        let slot = &mut cursor[c as usize];
                        // SAFETY: `*slot < acc = order.len()` and no other chunk writes this
                        // slot (see 3. above).
                        unsafe { *target.ptr().add(*slot as usize) = (base + j) as u32 };
                        *slot += 1;
                    }
                }
            });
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
            .with_min_len(1024)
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
        let mut multi_block = 0;
        for (i, &pi) in sorted.iter().enumerate() {
            // the branch-free filter visits the same pairs, in index order, with the same bits
            // (rows here hold about 60 candidates: several blocks per range)
            let mut plain = Vec::new();
            let ranges = cl.ranges_at(pi);
            for r in ranges.as_slice() {
                for j in r.start as usize..r.end as usize {
                    let (dx, dy) = (pi[0] - (sorted[j][0] + r.shift_x), pi[1] - sorted[j][1]);
                    let r2 = dx * dx + dy * dy;
                    if r2 < support * support && r2 > 0.0 {
                        plain.push((j, dx.to_bits(), dy.to_bits(), r2.to_bits()));
                    }
                }
            }
            let mut filtered = Vec::new();
            ranges.for_each_in_support(&sorted, pi, support * support, |j, dx, dy, r2| {
                filtered.push((j, dx.to_bits(), dy.to_bits(), r2.to_bits()))
            });
            assert_eq!(
                filtered, plain,
                "particle {i} at {pi:?}, periodic {periodic}"
            );
            let longest = ranges.as_slice().iter().map(|r| r.end - r.start).max();
            multi_block += usize::from(longest > Some(SUPPORT_BLOCK as u32));
            // the cell list finds every neighbour (r² > 0 is j ≠ i: no two points coincide)
            let mut found: Vec<usize> = plain.iter().map(|p| p.0).collect();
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
        assert!(
            multi_block > 100,
            "only {multi_block} particles had a range of several blocks"
        );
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

    #[test]
    fn floor_i64_is_floor() {
        for x in [
            -3.0, -2.5, -1.0, -0.999, -1e-300, -0.0, 0.0, 1e-300, 0.5, 0.999, 1.0, 2.5, 1e6, 7e15,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
        assert_eq!(floor_i64(f64::NAN), 0);
        assert_eq!(floor_i64(1e300), i64::MAX);
        assert_eq!(floor_i64(-1e300), i64::MIN);
    }

    /// The counting sort, in any number of chunks, gives the order of a library stable sort
    /// by cell (drops removed) and the matching cell starts, with empty cells and chunks that do
    /// not divide the count; a second sort on the same list (stale cursors from the first)
    /// gives the same.
    #[test]
    fn chunked_sort_equals_a_stable_sort_by_cell() {
        let grid = Grid::new([0.0, 0.0], [1.0, 0.5], 0.05, false).unwrap();
        let n_cells = grid.cells();
        let mut seed = 11u64;
        // nearly sorted (as after one step), with a tail of random cells and 3 % drops
        let mut cells: Vec<u32> = (0..40_011usize)
            .map(|i| {
                let r = rng(&mut seed);
                if r < 0.03 {
                    DROP
                } else if r < 0.2 {
                    (rng(&mut seed) * n_cells as f64) as u32
                } else {
                    (i * n_cells / 40_011) as u32
                }
            })
            .collect();
        cells[0] = DROP;
        let mut expected: Vec<u32> = (0..cells.len() as u32)
            .filter(|&i| cells[i as usize] != DROP)
            .collect();
        expected.sort_by_key(|&i| cells[i as usize]); // stable
        let mut expected_start = vec![0u32; n_cells + 1];
        for &i in &expected {
            expected_start[cells[i as usize] as usize + 1] += 1;
        }
        for c in 0..n_cells {
            expected_start[c + 1] += expected_start[c];
        }
        for chunks in [1, 2, 3, 5, 8] {
            let mut cl = CellList::new(grid.clone());
            let mut order = vec![7; 3];
            for _ in 0..2 {
                cl.sort_in_chunks(&cells, &mut order, chunks);
                assert_eq!(order, expected, "{chunks} chunks");
                assert_eq!(cl.cell_start, expected_start, "{chunks} chunks");
            }
        }
        let mut cl = CellList::new(grid.clone());
        let mut order = vec![7; 3];
        cl.sort_in_chunks(&[], &mut order, 2);
        assert!(order.is_empty() && cl.cell_start.iter().all(|&s| s == 0));
        // through the public entry point on a 2-thread pool (≥ 4 096 particles: chunked)
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let mut cl = CellList::new(grid);
        let mut order = Vec::new();
        pool.install(|| cl.sort(&cells, &mut order));
        assert_eq!(order, expected);
    }
}

//! Stage 4: which sampled cells are local minima of which types. A cell is a minimum of a type
//! where no sampled neighbour (the azimuth wraps, the pole touches every cell of the first row)
//! beats it; ties go to the earlier cell, so a flat plateau yields one seed. The four types are
//! compared side by side in one SSE comparison, and with AVX2 two neighbouring cells at once.

#[cfg(target_arch = "x86_64")]
use super::super::trig::Avx2;
use super::bounds::Run;
use super::tables::{Row, column};

/// Layout of the merit grid: every row of the tables (of varying width), row after row, the four
/// types side by side in each cell; the search uses rows `lo..rows.len()`, and cells it does not
/// sample (outside the cone) stay infinite.
pub(super) struct Grid<'a> {
    pub(super) rows: &'a [Row],
    pub(super) lo: usize,
}

impl Grid<'_> {
    /// Cells up to the end of the last row searched.
    pub(super) fn cells(&self) -> usize {
        let last = self.rows[self.rows.len() - 1];
        last.offset + last.width
    }

    #[inline]
    pub(super) fn index(&self, j: usize, k: usize) -> usize {
        self.rows[j].offset + k
    }

    /// Stage 4: the cells of the `runs` that are a local minimum of some type
    /// ([`Grid::local_minima`]), into `minima`, in the order sampled. A cell the bounds skipped
    /// between sampled ones is infinite, and a minimum only of types whose merit is infinite,
    /// which [`Cone::pick_seeds`] never takes.
    ///
    /// Where the processor has AVX2 (checked at run time), two neighbouring cells of a row away
    /// from its ends and from the first and last rows are compared with their neighbours at once
    /// ([`Grid::pair_minima_avx2`]): their merits and each neighbour's are eight consecutive
    /// values of the grid. The comparisons are the same, so are the minima.
    pub(super) fn minima(
        &self,
        merit: &[[f32; 4]],
        runs: &[Run],
        minima: &mut Vec<(usize, usize, usize, u8)>,
    ) {
        minima.clear();
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = Avx2::detect() {
            // SAFETY: an `Avx2` exists only where the processor has AVX2.
            unsafe { self.minima_avx2(avx2, merit, runs, minima) };
            return;
        }
        for run in runs {
            for (k, index) in run.cells() {
                let bits = self.local_minima(merit, run.j, k, index);
                if bits != 0 {
                    minima.push((run.j, k, index, bits));
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) fn minima_avx2(
        &self,
        _avx2: Avx2,
        merit: &[[f32; 4]],
        runs: &[Run],
        minima: &mut Vec<(usize, usize, usize, u8)>,
    ) {
        let hi = self.rows.len() - 1;
        for &Run { j, offset, cols, first, len } in runs {
            // Rows whose neighbours above and below are whole rows: not the pole's, not the last.
            let inner_row = j >= 2 && j < hi;
            let (mut kk, end) = (first, first + len);
            while kk < end {
                let k = column(kk, cols);
                let index = offset + k;
                // Both cells and all their neighbours in the row's interior: no wrapping.
                // A run's last cell is paired with the next cell of its row too; that one's bits
                // are not taken.
                if inner_row && k >= 1 && k + 2 < cols {
                    let bits = self.pair_minima_avx2(merit, index, cols);
                    let second = if kk + 1 < end { bits >> 4 } else { 0 };
                    for (cell, bits) in [(0, bits & 0b1111), (1, second)] {
                        if bits != 0 {
                            minima.push((j, k + cell, index + cell, bits));
                        }
                    }
                    kk += 2;
                } else {
                    let bits = self.local_minima(merit, j, k, index);
                    if bits != 0 {
                        minima.push((j, k, index, bits));
                    }
                    kk += 1;
                }
            }
        }
    }

    /// [`Grid::local_minima`] of the cells at `index` and `index + 1`, neighbours in a row of
    /// `cols` columns, neither at its ends nor in the first, second or last row: bits 0-3 for the
    /// first cell, 4-7 for the second.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    pub(super) fn pair_minima_avx2(&self, merit: &[[f32; 4]], index: usize, cols: usize) -> u8 {
        use std::arch::x86_64::*;
        assert!(
            index > cols && index + cols + 2 < merit.len(),
            "cell {index} of {} in rows of {cols}",
            merit.len()
        );
        let base = merit.as_ptr().cast::<f32>();
        // SAFETY: every cell read, index - cols - 1 to index + cols + 2, is in the grid (checked
        // above), and a cell is four f32 followed by the next cell's.
        let pair = |cell: usize| unsafe { _mm256_loadu_ps(base.add(4 * cell)) };
        let m = pair(index);
        let (up, down) = (index - cols, index + cols);
        // Earlier cells (left, and the row above) must be larger, later ones no smaller. Most cells
        // are beaten in their own row already: those two first. (Loops, as in `merits_avx2`.)
        let mut all = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GT_OQ>(pair(index - 1), m),
            _mm256_cmp_ps::<_CMP_GE_OQ>(pair(index + 1), m),
        );
        if _mm256_movemask_ps(all) == 0 {
            return 0;
        }
        for i in [up - 1, up, up + 1] {
            all = _mm256_and_ps(all, _mm256_cmp_ps::<_CMP_GT_OQ>(pair(i), m));
        }
        for i in [down - 1, down, down + 1] {
            all = _mm256_and_ps(all, _mm256_cmp_ps::<_CMP_GE_OQ>(pair(i), m));
        }
        _mm256_movemask_ps(all) as u8
    }

    /// For each of the four types, whether cell `(j, k)` (at `index`) is no worse than every
    /// sampled neighbour (the azimuth wraps around; the pole is adjacent to every cell of row 1):
    /// bit `t` is set where it is a minimum of type `t`. Ties go to the earlier cell, so a flat
    /// plateau yields one seed rather than many. The four types are compared side by side
    /// ([`not_beaten`]).
    ///
    /// Every row but the pole (row 0, one cell, just before row 1) has the same width, so the
    /// neighbours in the rows above and below are one width away.
    pub(super) fn local_minima(&self, merit: &[[f32; 4]], j: usize, k: usize, index: usize) -> u8 {
        let m = &merit[index];
        // A neighbour beats (j, k) if it is smaller, or equal and earlier in row-major order.
        let compare =
            |minimum: &mut u8, i: usize, earlier: bool| *minimum &= not_beaten(&merit[i], m, earlier);
        let mut minimum = 0b1111;
        let hi = self.rows.len() - 1;
        if j == 0 {
            if hi >= 1 {
                for kk in 0..self.rows[1].width {
                    compare(&mut minimum, self.index(1, kk), false);
                }
            }
            return minimum;
        }
        let cols = self.rows[j].width;
        let row_start = index - k;
        let left = if k == 0 { cols - 1 } else { k - 1 };
        let right = if k + 1 == cols { 0 } else { k + 1 };
        compare(&mut minimum, row_start + left, left < k);
        compare(&mut minimum, row_start + right, right < k);
        // Most cells are beaten in their own row for every type already.
        if minimum == 0 {
            return minimum;
        }
        if j > self.lo {
            if j == 1 {
                // The pole cell, just before row 1.
                compare(&mut minimum, row_start - 1, true);
            } else {
                let up = row_start - cols;
                for kk in [left, k, right] {
                    compare(&mut minimum, up + kk, true);
                }
            }
        }
        if j < hi {
            let down = row_start + cols;
            for kk in [left, k, right] {
                compare(&mut minimum, down + kk, false);
            }
        }
        minimum
    }
}

/// Bit `t` set where `other`'s merit of type `t` does not beat `m`'s: is larger, or, unless
/// `other` comes `earlier`, equal. (Merits are never NaN: infinite where not sampled, else in
/// `[0, 1]`.) On x86-64 one SSE comparison of the four types; elsewhere [`not_beaten_by_type`].
#[inline(always)]
pub(super) fn not_beaten(other: &[f32; 4], m: &[f32; 4], earlier: bool) -> u8 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cmpge_ps, _mm_cmpgt_ps, _mm_loadu_ps, _mm_movemask_ps};
        // SAFETY: SSE is part of x86-64 (every build enables it), and each load reads the four
        // f32 of a `[f32; 4]`.
        unsafe {
            let (o, m) = (_mm_loadu_ps(other.as_ptr()), _mm_loadu_ps(m.as_ptr()));
            let not_beaten = if earlier { _mm_cmpgt_ps(o, m) } else { _mm_cmpge_ps(o, m) };
            _mm_movemask_ps(not_beaten) as u8
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    not_beaten_by_type(other, m, earlier)
}

/// [`not_beaten`], type by type.
#[cfg(any(test, not(target_arch = "x86_64")))]
pub(super) fn not_beaten_by_type(other: &[f32; 4], m: &[f32; 4], earlier: bool) -> u8 {
    (0..4).fold(0, |bits, t| {
        let kept = if earlier { other[t] > m[t] } else { other[t] >= m[t] };
        bits | u8::from(kept) << t
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_comparison_of_the_four_types_is_four_comparisons() {
        let values = [0.0, 1e-7, 0.25, 0.25, 1.0, f32::INFINITY];
        let mut cases = 0;
        for a in values {
            for b in values {
                for earlier in [false, true] {
                    let other = [a, b, a, f32::INFINITY];
                    let m = [b, b, 0.25, a];
                    assert_eq!(
                        not_beaten(&other, &m, earlier),
                        not_beaten_by_type(&other, &m, earlier),
                        "{other:?} against {m:?}, earlier {earlier}"
                    );
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 72);
    }
}

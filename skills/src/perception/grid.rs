//! The organised frame the segmentation stages share ([`Frame`]: its points, its size, the
//! camera's centre and angular pitch), and the pixel window every stage looks at: the
//! neighbours of a pixel within a radius, clipped at the image border, in one place so the
//! border arithmetic is written (and tested) once.

use super::pitch::visible_area;

/// An organised frame as the segmentation sees it.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// Robot-frame points, row by row (NaN where there is no return).
    pub points: &'a [[f32; 3]],
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// The camera's centre, in the points' frame.
    pub viewpoint: [f32; 3],
    /// The camera's angular pitch (rad; `pitch::angular_pitch`).
    pub pitch: f64,
}

impl Frame<'_> {
    /// Whether the points fill the `width` x `height` grid.
    pub fn consistent(&self) -> bool {
        self.width.checked_mul(self.height) == Some(self.points.len())
    }

    /// The area (m^2) the pixels `members` show the camera (`pitch::visible_area`).
    pub fn area(&self, members: &[u32]) -> f64 {
        visible_area(self.points, members, self.viewpoint, self.pitch)
    }
}

/// The indices of the set `flags`, in order. A frame's flags (the pixels set aside, the loose
/// ones) are mostly unset and the set ones lie together: a block of 32 flags is skipped by one
/// reduction (a loop the compiler vectorises), and only a block with a flag set is scanned flag
/// by flag.
pub fn set_flags(flags: &[bool]) -> impl Iterator<Item = usize> + '_ {
    const BLOCK: usize = 32;
    flags
        .chunks(BLOCK)
        .enumerate()
        .filter(|(_, block)| block.iter().fold(false, |any, &f| any | f))
        .flat_map(|(b, block)| {
            block
                .iter()
                .enumerate()
                .filter(|(_, f)| **f)
                .map(move |(i, _)| b * BLOCK + i)
        })
}

/// Pixel `i`'s column and row in an image `width` pixels wide. In 32 bits where both fit (every
/// organised frame here: its pixels are indexed by `u32`), a fraction of the latency of a
/// 64-bit division, in the loops that ask it of every pixel they visit.
#[inline]
pub fn column_row(i: usize, width: usize) -> (usize, usize) {
    match (u32::try_from(i), u32::try_from(width)) {
        (Ok(i), Ok(w)) if w > 0 => ((i % w) as usize, (i / w) as usize),
        _ => (i % width, i / width),
    }
}

/// Calls `f(du, dv, j)` with each of the eight neighbours `j` of pixel `i` at `(u, v)` in a
/// `width` x `height` image that lie inside it, and their offsets, row by row as [`window`]
/// gives them (the pixel itself left out). Off the border, which is where most pixels are, the
/// eight are fixed offsets from `i`, with no clipping: the patches' flood steps through them
/// for every pixel it takes, and the normals (`surfaces.rs`) for every pixel of a cluster the
/// cut may part (the clustering's flood, whose test per neighbour is larger, gained nothing
/// from it).
#[inline]
pub fn for_each_neighbour(
    i: usize,
    (u, v): (usize, usize),
    width: usize,
    height: usize,
    mut f: impl FnMut(isize, isize, usize),
) {
    debug_assert_eq!(i, v * width + u, "pixel {i} is not at ({u}, {v})");
    if u > 0 && v > 0 && u + 1 < width && v + 1 < height {
        for (du, dv, j) in [
            (-1, -1, i - width - 1),
            (0, -1, i - width),
            (1, -1, i - width + 1),
            (-1, 0, i - 1),
            (1, 0, i + 1),
            (-1, 1, i + width - 1),
            (0, 1, i + width),
            (1, 1, i + width + 1),
        ] {
            f(du, dv, j);
        }
    } else {
        window(u, v, 1, width, height).for_each(|(du, dv, j)| {
            if j != i {
                f(du, dv, j);
            }
        });
    }
}

/// The pixels of the `(2 radius + 1)^2` window around pixel `(u, v)` of a `width` x `height`
/// image that lie inside it, the pixel itself included: `(du, dv, index)`, row by row.
pub fn window(u: usize, v: usize, radius: usize, width: usize, height: usize) -> Window {
    let (u0, v0) = (u.saturating_sub(radius), v.saturating_sub(radius));
    let u1 = (u + radius).min(width.saturating_sub(1));
    let v1 = (v + radius).min(height.saturating_sub(1));
    Window {
        centre: (u as isize, v as isize),
        width,
        cols: (u0, u1),
        rows_end: v1,
        at: (u0, v0),
        done: width == 0 || height == 0 || u >= width || v >= height,
    }
}

/// The iterator of [`window`]: the clipped rows and columns, worked out once.
#[derive(Debug, Clone)]
pub struct Window {
    centre: (isize, isize),
    width: usize,
    cols: (usize, usize),
    rows_end: usize,
    at: (usize, usize),
    done: bool,
}

impl Iterator for Window {
    type Item = (isize, isize, usize);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let (uu, vv) = self.at;
        let item = (
            uu as isize - self.centre.0,
            vv as isize - self.centre.1,
            vv * self.width + uu,
        );
        if uu < self.cols.1 {
            self.at.0 += 1;
        } else if vv < self.rows_end {
            self.at = (self.cols.0, vv + 1);
        } else {
            self.done = true;
        }
        Some(item)
    }

    /// The rest of the window, row by row, as two plain loops: `for_each` and the adapters
    /// built on `fold` take this path, with no test per pixel of where the next one is (the
    /// clustering, the patches' flood and the normals visit every window of the frame).
    #[inline]
    fn fold<B, F: FnMut(B, Self::Item) -> B>(self, init: B, mut f: F) -> B {
        let mut acc = init;
        if self.done {
            return acc;
        }
        let (cu, cv) = self.centre;
        let (u0, u1) = self.cols;
        let (mut uu, v0) = self.at;
        for vv in v0..=self.rows_end {
            let row = vv * self.width;
            let dv = vv as isize - cv;
            for u in uu..=u1 {
                acc = f(acc, (u as isize - cu, dv, row + u));
            }
            uu = u0;
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_flags_lists_every_set_flag_in_order_across_blocks() {
        let mut flags = vec![false; 100];
        for i in [0, 31, 32, 33, 63, 64, 99] {
            flags[i] = true;
        }
        let got: Vec<usize> = set_flags(&flags).collect();
        assert_eq!(got, [0, 31, 32, 33, 63, 64, 99]);
        assert_eq!(set_flags(&[]).count(), 0);
        assert_eq!(set_flags(&[false; 70]).count(), 0);
    }

    #[test]
    fn the_window_is_clipped_at_the_border_and_never_wraps_to_the_next_row() {
        // A corner pixel of a 4 x 3 image: 4 of its 9 window pixels are inside.
        let corner: Vec<_> = window(0, 0, 1, 4, 3).collect();
        assert_eq!(corner, [(0, 0, 0), (1, 0, 1), (0, 1, 4), (1, 1, 5)]);
        // The last pixel of the first row: no neighbour from the start of the next row.
        let end: Vec<usize> = window(3, 0, 1, 4, 3).map(|x| x.2).collect();
        assert_eq!(end, [2, 3, 6, 7]);
        assert_eq!(window(1, 1, 1, 4, 3).count(), 9);
        assert_eq!(window(0, 0, 0, 1, 1).collect::<Vec<_>>(), [(0, 0, 0)]);
    }

    #[test]
    fn column_and_row_agree_with_plain_division() {
        for (i, w) in [
            (0, 1),
            (175, 176),
            (176, 176),
            (25_343, 176),
            (1 << 40, 3),
            (7, 1 << 33),
        ] {
            assert_eq!(column_row(i, w), (i % w, i / w), "{i} in {w}");
        }
    }

    #[test]
    fn the_neighbours_are_the_window_without_the_pixel() {
        for (u, v) in [(0, 0), (3, 0), (1, 1), (2, 1), (3, 2), (0, 2)] {
            let i = v * 4 + u;
            let want: Vec<(isize, isize, usize)> =
                window(u, v, 1, 4, 3).filter(|x| x.2 != i).collect();
            let mut got = Vec::new();
            for_each_neighbour(i, (u, v), 4, 3, |du, dv, j| got.push((du, dv, j)));
            assert_eq!(got, want, "({u}, {v})");
        }
    }

    #[test]
    fn folding_the_window_visits_what_stepping_through_it_does() {
        for (u, v) in [(0, 0), (3, 0), (1, 1), (3, 2), (2, 1)] {
            for radius in 0..3 {
                let stepped: Vec<_> = window(u, v, radius, 4, 3).collect();
                let mut folded = Vec::new();
                window(u, v, radius, 4, 3).for_each(|x| folded.push(x));
                assert_eq!(folded, stepped, "({u}, {v}) radius {radius}");
                // Part way through, the rest.
                let mut w = window(u, v, radius, 4, 3);
                let first = w.next();
                let rest: Vec<_> = w.fold(Vec::new(), |mut a, x| {
                    a.push(x);
                    a
                });
                assert_eq!(first.into_iter().chain(rest).collect::<Vec<_>>(), stepped);
            }
        }
    }
}

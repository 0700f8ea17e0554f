//! The pixel window every stage on the organised frame looks at: the neighbours of a pixel
//! within a radius, clipped at the image border, in one place so the border arithmetic is
//! written (and tested) once.

/// The pixels of the `(2 radius + 1)^2` window around pixel `(u, v)` of a `width` x `height`
/// image that lie inside it, the pixel itself included: `(du, dv, index)`, row by row.
pub fn window(
    u: usize,
    v: usize,
    radius: usize,
    width: usize,
    height: usize,
) -> impl Iterator<Item = (isize, isize, usize)> {
    let r = radius as isize;
    let (u, v) = (u as isize, v as isize);
    let (w, h) = (width as isize, height as isize);
    (-r..=r)
        .filter(move |dv| (0..h).contains(&(v + dv)))
        .flat_map(move |dv| {
            (-r..=r)
                .filter(move |du| (0..w).contains(&(u + du)))
                .map(move |du| (du, dv, ((v + dv) * w + u + du) as usize))
        })
}

#[cfg(test)]
mod tests {
    use super::*;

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
}

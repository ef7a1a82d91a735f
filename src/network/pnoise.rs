//! float32 port of `noise.pnoise2` (PyPI `noise` 1.2.2, C extension), single octave.
//!
//! The authors' landscape is `pnoise2(g[r], g[c], repeatx=4, repeaty=4)`; the direction index is
//! `round(7·(n − min n))`, so a last-bit difference can move a neuron to another direction. Every
//! operation is therefore done in f32, in the C code's evaluation order (x86-64 SSE, no FMA).

/// Ken Perlin's reference permutation of 0..=255 (the table of "Improved Noise", 2002).
const PERM: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// The 2-D gradients: first two components of the package's 16-entry GRAD3 table.
const GRAD2: [[f32; 2]; 16] = [
    [1.0, 1.0],
    [-1.0, 1.0],
    [1.0, -1.0],
    [-1.0, -1.0],
    [1.0, 0.0],
    [-1.0, 0.0],
    [1.0, 0.0],
    [-1.0, 0.0],
    [0.0, 1.0],
    [0.0, -1.0],
    [0.0, 1.0],
    [0.0, -1.0],
    [1.0, 0.0],
    [-1.0, 0.0],
    [0.0, -1.0],
    [0.0, 1.0],
];

/// The C table is the permutation written out twice, so indices up to 511 are valid.
fn perm(index: i32) -> i32 {
    PERM[(index as usize) & 255] as i32
}

fn lerp(t: f32, a: f32, b: f32) -> f32 {
    a + t * (b - a)
}

/// Quintic fade 6t⁵ − 15t⁴ + 10t³, as `t·t·t · (t·(t·6 − 15) + 10)`.
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn grad2(hash: i32, x: f32, y: f32) -> f32 {
    let g = GRAD2[(hash & 15) as usize];
    x * g[0] + y * g[1]
}

/// C `(int)` of a float: truncation toward zero (saturating in Rust; the lattice coordinates
/// here are small, so saturation never happens for finite inputs of sane size).
fn to_int(v: f32) -> i32 {
    v as i32
}

/// `noise2(x, y, repeatx, repeaty, base)` of `_perlin.c`: one octave of improved Perlin noise.
pub fn noise2(x: f32, y: f32, repeat_x: f32, repeat_y: f32, base: i32) -> f32 {
    // Lattice cell, wrapped by fmodf (Rust's `%` on floats is C fmodf).
    let i = to_int((x % repeat_x).floor());
    let j = to_int((y % repeat_y).floor());
    let ii = to_int((i + 1) as f32 % repeat_x);
    let jj = to_int((j + 1) as f32 % repeat_y);
    let i = (i & 255) + base;
    let j = (j & 255) + base;
    let ii = (ii & 255) + base;
    let jj = (jj & 255) + base;

    // The fractional part is taken from the unwrapped coordinate, as in the C code.
    let x = x - x.floor();
    let y = y - y.floor();
    let fx = fade(x);
    let fy = fade(y);

    let a = perm(i);
    let aa = perm(a + j);
    let ab = perm(a + jj);
    let b = perm(ii);
    let ba = perm(b + j);
    let bb = perm(b + jj);

    lerp(
        fy,
        lerp(fx, grad2(perm(aa), x, y), grad2(perm(ba), x - 1.0, y)),
        lerp(
            fx,
            grad2(perm(ab), x, y - 1.0),
            grad2(perm(bb), x - 1.0, y - 1.0),
        ),
    )
}

/// `noise.pnoise2(x, y, octaves=1, repeatx, repeaty, base)` as Python sees it: the f64
/// arguments are rounded to f32 on the way in (PyArg "f") and the f32 result is widened.
pub fn pnoise2(x: f64, y: f64, repeat_x: f64, repeat_y: f64, base: i32) -> f64 {
    noise2(x as f32, y as f32, repeat_x as f32, repeat_y as f32, base) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gradient noise vanishes at every lattice point (all offsets are zero there).
    #[test]
    fn zero_at_lattice_points() {
        for xi in 0..8 {
            for yi in 0..8 {
                assert_eq!(noise2(xi as f32, yi as f32, 4.0, 4.0, 0), 0.0);
            }
        }
    }
}

//! Big-endian field access that cannot panic: out-of-range reads give zero
//! and out-of-range writes do nothing. Callers check lengths first; these
//! helpers only make the remaining paths provably panic-free.

/// Four bytes at `at`, or zeros if the slice is too short.
pub(crate) fn word(b: &[u8], at: usize) -> [u8; 4] {
    at.checked_add(4)
        .and_then(|end| b.get(at..end))
        .and_then(|s| s.try_into().ok())
        .unwrap_or_default()
}

pub(crate) fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_be_bytes(word(b, at))
}

pub(crate) fn i32_at(b: &[u8], at: usize) -> i32 {
    i32::from_be_bytes(word(b, at))
}

pub(crate) fn f32_at(b: &[u8], at: usize) -> f32 {
    f32::from_be_bytes(word(b, at))
}

pub(crate) fn u16_at(b: &[u8], at: usize) -> u16 {
    let hi = b.get(at).copied().unwrap_or(0);
    let lo = at
        .checked_add(1)
        .and_then(|i| b.get(i))
        .copied()
        .unwrap_or(0);
    u16::from_be_bytes([hi, lo])
}

pub(crate) fn i16_at(b: &[u8], at: usize) -> i16 {
    u16_at(b, at).cast_signed()
}

/// `N` floats starting at `at`.
pub(crate) fn f32s_at<const N: usize>(b: &[u8], at: usize) -> [f32; N] {
    core::array::from_fn(|i| f32_at(b, at + 4 * i))
}

/// Writes `src` at `at` if it fits.
pub(crate) fn put(b: &mut [u8], at: usize, src: &[u8]) {
    if let Some(dst) = at.checked_add(src.len()).and_then(|end| b.get_mut(at..end)) {
        dst.copy_from_slice(src);
    }
}

pub(crate) fn put_f32s(b: &mut [u8], at: usize, v: &[f32]) {
    for (i, x) in v.iter().enumerate() {
        put(b, at + 4 * i, &x.to_be_bytes());
    }
}

/// Whether the `n` floats from `at` are finite; `Err(offset)` of the first that is not.
pub(crate) fn check_finite(b: &[u8], at: usize, n: usize) -> Result<(), usize> {
    (0..n)
        .map(|i| at + 4 * i)
        .find(|&o| !f32_at(b, o).is_finite())
        .map_or(Ok(()), Err)
}

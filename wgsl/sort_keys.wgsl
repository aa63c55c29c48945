// Order-preserving map from f32 to u32 keys, for sorting floats (depth, distance) with the u32
// bitonic sort. The numpy twin is pywgsmoke.gpu.sort.float_keys; a test checks they agree bit for
// bit.

// Positive floats order like their bit patterns, negative ones in reverse: setting the sign
// bit of positives and inverting negatives gives one ascending u32 order. -0.0 maps to
// 0x7FFFFFFF and +0.0 to 0x80000000, adjacent. Every NaN maps to 0xFFFFFFFF, above +inf, so
// NaNs sort last instead of scattering by their sign bit.
fn f32_to_sortable_u32(x: f32) -> u32 {
    let bits = bitcast<u32>(x);
    // Tested on the bits: `x != x` may be folded away by a fast-math compiler.
    if ((bits & 0x7FFFFFFFu) > 0x7F800000u) {
        return 0xFFFFFFFFu;
    }
    if ((bits & 0x80000000u) != 0u) {
        return ~bits;
    }
    return bits | 0x80000000u;
}

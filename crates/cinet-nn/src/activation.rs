//! Branch-free f32 `exp`, `sigmoid` and `tanh` that the compiler can vectorise (libm's are
//! calls, about 15% of LSTM training time).
//!
//! Owns: [`exp_f32`], [`sigmoid_f32`], [`tanh_f32`]. Accuracy: `exp` within 2 ulp on the clamped
//! range (Cephes `expf` polynomial); `sigmoid` and `tanh` within 2e-7 absolute, checked below
//! against f64. The f64 path keeps the standard library's functions.

/// e^x for x clamped to [-87.3, 88.3] (results stay normal and finite).
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    let x = x.clamp(-87.3, 88.3);
    // n = round(x / ln 2) by the 1.5·2^23 trick (round to nearest even; |x / ln 2| < 2^22):
    // `shifted` is 1.5·2^23 + n exactly, so its low mantissa bits hold n as an integer.
    let shifted = x * std::f32::consts::LOG2_E + 12_582_912.0;
    let n = shifted - 12_582_912.0;
    let r = x - n * 0.693_359_4 - n * -2.121_944_4e-4;
    let p = 1.987_569_1e-4_f32;
    let p = p * r + 1.398_199_9e-3;
    let p = p * r + 8.333_452e-3;
    let p = p * r + 4.166_579_6e-2;
    let p = p * r + 1.666_666_5e-1;
    let p = p * r + 0.5; // Cephes: 5.0000001e-1, which rounds to 0.5 in f32
    let y = p * r * r + r + 1.0;
    // 2^n from those bits, not from `n as i32`: that cast saturates and maps NaN to 0,
    // which does not vectorise (a compare and a move a lane).
    let n_int = shifted.to_bits().wrapping_sub(0x4B40_0000);
    y * f32::from_bits(n_int.wrapping_add(127) << 23)
}

/// 1 / (1 + e^-x).
#[inline(always)]
pub fn sigmoid_f32(x: f32) -> f32 {
    1.0 / (1.0 + exp_f32(-x))
}

/// tanh x = 1 - 2 / (e^{2x} + 1).
#[inline(always)]
pub fn tanh_f32(x: f32) -> f32 {
    1.0 - 2.0 / (exp_f32(2.0 * x) + 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`exp_f32`] as first written, with 2^n from `n as i32`.
    fn exp_f32_by_cast(x: f32) -> f32 {
        let x = x.clamp(-87.3, 88.3);
        let n = (x * std::f32::consts::LOG2_E + 12_582_912.0) - 12_582_912.0;
        let r = x - n * 0.693_359_4 - n * -2.121_944_4e-4;
        let p = 1.987_569_1e-4_f32;
        let p = p * r + 1.398_199_9e-3;
        let p = p * r + 8.333_452e-3;
        let p = p * r + 4.166_579_6e-2;
        let p = p * r + 1.666_666_5e-1;
        let p = p * r + 0.5;
        let y = p * r * r + r + 1.0;
        y * f32::from_bits(((n as i32 + 127) as u32) << 23)
    }

    #[test]
    fn two_to_the_n_from_the_bits_is_the_cast_bit_for_bit() {
        // Every f32 from -100 to 100 on a fine grid, the clamp's edges and the odd values:
        // trained networks and files hold activations computed the first way.
        let odd = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 0.0, -0.0, 1e-40, -87.3, 88.3];
        let grid = (-2_000_000..=2_000_000).map(|i| i as f32 * 5e-5);
        for x in grid.chain(odd) {
            let (new, old) = (exp_f32(x), exp_f32_by_cast(x));
            assert!(new.to_bits() == old.to_bits() || (new.is_nan() && old.is_nan()), "{x}");
        }
    }

    #[test]
    fn close_to_f64_everywhere() {
        let (mut e, mut s, mut t) = (0.0f64, 0.0f64, 0.0f64);
        for i in -200_000..=200_000 {
            let x = i as f32 * 1e-4 * 4.0; // [-80, 80]
            let xd = x as f64;
            e = e.max(((exp_f32(x) as f64 - xd.exp()) / xd.exp()).abs());
            s = s.max((sigmoid_f32(x) as f64 - 1.0 / (1.0 + (-xd).exp())).abs());
            t = t.max((tanh_f32(x) as f64 - xd.tanh()).abs());
        }
        assert!(e < 3e-7 && s < 2e-7 && t < 2e-7, "exp {e:e}, sigmoid {s:e}, tanh {t:e}");
        assert_eq!(tanh_f32(1e6), 1.0);
        assert_eq!(tanh_f32(-1e6), -1.0);
        assert!(sigmoid_f32(-1e6) < 1e-37 && sigmoid_f32(1e6) == 1.0);
        assert!(exp_f32(f32::NEG_INFINITY) > 0.0 && exp_f32(1e9).is_finite());
    }
}

//! A branch-free `exp` for the activations, so that the per-field loop vectorises.
//!
//! `f64::exp` is a call into the C library that the compiler cannot vectorise; it was a third
//! of the prediction time. This version uses only multiplications, additions and integer bit
//! operations, is accurate to a few units in the last place (checked against `f64::exp` in the
//! tests) and gives the same bits on every machine (no table, no fused multiply-add).

/// Below this argument the result is flushed to 0: `exp(−708) ≈ 3e-308` is the smallest value
/// that stays a normal number. An activation that small relative to the nearest field cannot
/// change a prediction.
const MIN_ARGUMENT: f64 = -708.0;

/// `1.5·2⁵²`: adding it rounds a double of magnitude < 2⁵¹ to the nearest integer, which then
/// sits in the low bits of the sum's representation.
const SHIFTER: f64 = 6_755_399_441_055_744.0;

/// ln 2 split so that `k·LN2_HI` is exact for |k| < 2¹¹ (the fdlibm constants).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

/// Degree of the Taylor polynomial of `exp(r)` on |r| ≤ ln2/2: the remainder
/// `0.347¹⁴/14! ≈ 4e-18` is below half an ulp.
const DEGREE: usize = 13;

/// `1/n!` for `n = 0..=DEGREE`.
const INVERSE_FACTORIALS: [f64; DEGREE + 1] = {
    let mut table = [1.0; DEGREE + 1];
    let mut factorial = 1.0;
    let mut n = 1;
    while n <= DEGREE {
        factorial *= n as f64;
        table[n] = 1.0 / factorial;
        n += 1;
    }
    table
};

/// `exp(t)` for `t ≤ 0` (any `t` below −708 gives 0).
#[inline(always)]
pub(crate) fn exp_nonpositive(t: f64) -> f64 {
    let clamped = t.max(MIN_ARGUMENT);
    let shifted = clamped * std::f64::consts::LOG2_E + SHIFTER;
    let k = shifted - SHIFTER;
    let r = (clamped - k * LN2_HI) - k * LN2_LO;
    let mut p = INVERSE_FACTORIALS[DEGREE];
    for coefficient in INVERSE_FACTORIALS[..DEGREE].iter().rev() {
        p = p * r + coefficient;
    }
    // 2^k from the integer k held in the low bits of `shifted` (k + 1023 ∈ [2, 1023]).
    let two_to_k = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    if t < MIN_ARGUMENT {
        0.0
    } else {
        p * two_to_k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_exp_to_a_few_ulp() {
        let mut worst = 0.0_f64;
        for i in 0..=2_000_000 {
            let t = -708.0 * f64::from(i) / 2_000_000.0;
            let exact = t.exp();
            worst = worst.max((exp_nonpositive(t) - exact).abs() / exact);
        }
        assert!(worst < 4.0 * f64::EPSILON, "max relative error {worst:e}");
    }

    #[test]
    fn ln2_split_sums_to_ln2() {
        assert_eq!(LN2_HI + LN2_LO, std::f64::consts::LN_2);
        assert_eq!(LN2_HI.to_bits() & 0x1f_ffff, 0, "k·LN2_HI must be exact");
    }

    #[test]
    fn exact_at_zero_and_flushed_far_below() {
        assert_eq!(exp_nonpositive(0.0), 1.0);
        assert_eq!(exp_nonpositive(-0.0), 1.0);
        assert_eq!(exp_nonpositive(-708.5), 0.0);
        assert_eq!(exp_nonpositive(f64::NEG_INFINITY), 0.0);
    }
}

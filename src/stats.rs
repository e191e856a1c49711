//! Order statistics shared by the stages: one median instead of one per module.

/// Median of `v` by selection (reorders `v`; O(n), no full sort): the middle value, or the
/// mean of the two middle values for an even length, as `numpy.median`. NaNs order by
/// `f64::total_cmp`. `None` for an empty slice (each caller says what that means for it).
pub(crate) fn median_in_place(v: &mut [f64]) -> Option<f64> {
    let n = v.len();
    if n == 0 {
        return None;
    }
    let (lower, upper, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let hi = *upper;
    Some(if n % 2 == 1 {
        hi
    } else {
        let lo = lower.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lo + hi)
    })
}

#[cfg(test)]
mod tests {
    use super::median_in_place;

    #[test]
    fn median_of_even_odd_and_empty() {
        assert_eq!(median_in_place(&mut [3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median_in_place(&mut [4.0, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median_in_place(&mut [-1.0, 7.0]), Some(3.0));
        assert_eq!(median_in_place(&mut []), None);
    }
}

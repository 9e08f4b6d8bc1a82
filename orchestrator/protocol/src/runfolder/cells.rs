//! The cells of the project's CSV files (the run folder's, the report's, the sweep's): one
//! rule for a number, so every file writes the same value the same way.

/// A number for a CSV cell: Rust's shortest form that reads back to the same `f64`, and an
/// empty cell for NaN or an infinity (no value: what a reader of the file sees as missing).
pub fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn finite_numbers_round_trip_and_the_rest_are_empty() {
        for x in [0.0, -0.0, 1.0, 0.1, 1.0 / 3.0, 6.02e23, -1.5e-300, f64::MAX, f64::MIN_POSITIVE] {
            let s = number(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x} -> {s}");
        }
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(2.0), "2");
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(number(x), "");
        }
    }
}

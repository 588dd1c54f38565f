//! Floats written exactly as Python's `repr(float)` writes them, so that our result
//! files are byte-identical to fmpy's and can be compared with `cmp`.
//!
//! Python prints the shortest decimal digits that read back to the same double (the
//! closest such string; exact halfway cases round to even), positionally when the
//! first digit's decimal exponent is in `-4..16` (with `.0` added to integers), else as
//! `d.ddde±XX` with at least two exponent digits. `ryu` produces the same digits (core's
//! `{:e}` does not: it rounds halfway cases away from zero) and the same positional
//! layout except at exponent -5, so only that range and the exponent's spelling are
//! rewritten here. Result files hold hundreds of thousands of values: the common case
//! is one copy of ryu's text (`cargo run --release --example float_format_speed`
//! compares the costs).

/// `repr(value)` as Python 3 prints it.
pub fn python_float(value: f64) -> String {
    let mut text = String::with_capacity(24);
    push_python_float(&mut text, value);
    text
}

/// [`python_float`] appended to `out`.
pub fn push_python_float(out: &mut String, value: f64) {
    if !value.is_finite() {
        let text = if value.is_nan() {
            "nan"
        } else if value > 0.0 {
            "inf"
        } else {
            "-inf"
        };
        return out.push_str(text);
    }
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(value);
    let bytes = text.as_bytes();
    // ryu's exponent, when there is one, is among the last 5 bytes: `e-324`, `e16`.
    let tail = bytes.len().saturating_sub(5);
    if let Some(e) = bytes[tail..].iter().position(|b| *b == b'e') {
        let e = tail + e;
        let (marker, digits) = match &text[e + 1..] {
            negative if negative.starts_with('-') => ("e-", &negative[1..]),
            positive => ("e+", positive),
        };
        out.push_str(&text[..e]);
        out.push_str(marker);
        if digits.len() < 2 {
            out.push('0');
        }
        out.push_str(digits);
        return;
    }
    let (sign, unsigned) = match text.strip_prefix('-') {
        Some(unsigned) => ("-", unsigned),
        None => ("", text),
    };
    if let Some(digits) = unsigned.strip_prefix("0.0000") {
        // 1e-5 <= |value| < 1e-4: ryu writes `0.0000123`, Python `1.23e-05`.
        out.push_str(sign);
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        out.push_str("e-05");
    } else {
        out.push_str(text);
    }
}

/// Writes a column of values in [`python_float`]'s layout, reusing the text when a
/// value repeats the one before it: envelopes (peaks, minima, maxima), parameters and
/// constants repeat for many rows of a result, and copying their text costs a few
/// nanoseconds where formatting it again costs tens.
#[derive(Debug, Default)]
pub struct FloatColumn {
    last: Option<u64>,
    text: String,
}

impl FloatColumn {
    /// Appends `value` to `out`.
    pub fn push(&mut self, out: &mut String, value: f64) {
        let bits = value.to_bits();
        if self.last == Some(bits) {
            return out.push_str(&self.text);
        }
        let start = out.len();
        push_python_float(out, value);
        self.text.clear();
        self.text.push_str(&out[start..]);
        self.last = Some(bits);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn matches_python_repr() {
        // Each expected string was printed by CPython 3.11's repr().
        let cases = [
            (1e16, "1e+16"),
            (1e-5, "1e-05"),
            (1e-4, "0.0001"),
            (123.0, "123.0"),
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1.2345678901234567e16, "1.2345678901234568e+16"),
            (1e15, "1000000000000000.0"),
            (9999999999999998.0, "9999999999999998.0"),
            (-2.5e-7, "-2.5e-07"),
            (5e-324, "5e-324"),
            (f64::MAX, "1.7976931348623157e+308"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (1.5, "1.5"),
            (123456789012345.6, "123456789012345.6"),
            (1e22, "1e+22"),
            (1.5e-300, "1.5e-300"),
            (-7.0, "-7.0"),
            (0.00012345, "0.00012345"),
            (100.0, "100.0"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ];
        for (value, expected) in cases {
            assert_eq!(python_float(value), expected, "{value:e}");
        }
    }

    #[test]
    fn a_column_writes_repeated_and_new_values_alike() {
        let values = [1.5, 1.5, -0.0, 0.0, 0.0, f64::NAN, f64::NAN, 2.5e-7, 1.5];
        let mut column = FloatColumn::default();
        let mut out = String::new();
        for value in values {
            column.push(&mut out, value);
            out.push(',');
        }
        let expected: String = values.iter().map(|v| python_float(*v) + ",").collect();
        assert_eq!(out, expected);
    }

    #[test]
    fn appends_to_what_is_there() {
        let mut line = String::from("1.0,");
        push_python_float(&mut line, -0.5);
        assert_eq!(line, "1.0,-0.5");
    }

    #[test]
    fn halfway_digits_round_to_even_as_python_does() {
        // Exactly 1127115726044091.25 and 596389836109873.25: two shortest candidates
        // are equally close, and Python (like ryu) takes the even one. Core's `{:e}`
        // takes the odd one, so this layout must not be built on it.
        let tie = f64::from_bits(14_055_739_300_300_123_885);
        assert_eq!(python_float(tie), "-1127115726044091.2");
        assert_eq!(
            python_float(596_389_836_109_873.0 + 0.25),
            "596389836109873.2"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn any_double_round_trips_in_python_layout(bits in any::<u64>()) {
            let value = f64::from_bits(bits);
            let text = python_float(value);
            if value.is_finite() {
                prop_assert_eq!(text.parse::<f64>().unwrap().to_bits(), bits);
                let scientific = text.contains('e');
                let magnitude = value.abs();
                let positional = magnitude == 0.0 || (1e-4..1e16).contains(&magnitude);
                prop_assert_eq!(scientific, !positional, "{}", text);
                prop_assert!(scientific || text.contains('.'), "{}", text);
            }
        }
    }
}

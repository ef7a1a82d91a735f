//! How the report prints numbers and networks (shared by the tables and the summary).

use super::verdict::Printed;

/// `x` with a little more precision than the paper printed.
pub fn fmt_like(p: &Printed, x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    match *p {
        Printed::Fixed { decimals, .. } => {
            if decimals == 0 && x.fract() == 0.0 {
                format!("{x:.0}")
            } else {
                // Two digits more than printed, but never beyond what an f64 holds (17 significant).
                let int_digits = if x.abs() >= 1.0 {
                    x.abs().log10().floor() as i64 + 1
                } else {
                    0
                };
                let lead_zeros = if x != 0.0 && x.abs() < 1.0 {
                    -(x.abs().log10().floor() as i64) - 1
                } else {
                    0
                };
                let max_decimals = (17 - int_digits + lead_zeros).max(0) as usize;
                format!("{:.*}", (decimals as usize + 2).min(max_decimals), x)
            }
        }
        Printed::Scientific { significant, .. } => {
            format!("{:.*e}", (significant as usize).min(16), x)
        }
        Printed::Range { .. } => format!("{x:.4}"),
    }
}

pub fn network_label(n: &str) -> &str {
    match n {
        "anisotropic" => "aniso",
        "random" => "random",
        _ => "—",
    }
}

//! Training curves: `progress.csv` to an SVG line chart (success rate and mean steps
//! against environment steps).

use std::fmt::Write;
use std::path::Path;

/// Renders the training curves of a run's `progress.csv`.
///
/// # Errors
/// A message when the file is unreadable or has no data row.
pub fn training_curves_svg(csv: &Path) -> Result<String, String> {
    let text = std::fs::read_to_string(csv).map_err(|e| e.to_string())?;
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() < 7 {
            continue;
        }
        let p = |i: usize| f[i].trim().parse::<f64>().unwrap_or(f64::NAN);
        rows.push((p(0), p(3), p(6)));
    }
    if rows.is_empty() {
        return Err("no evaluation rows yet".into());
    }
    let (w, h, m) = (720.0, 360.0, 50.0);
    let xmax = rows.iter().map(|r| r.0).fold(1.0, f64::max);
    let smax = rows
        .iter()
        .map(|r| r.2)
        .filter(|v| v.is_finite())
        .fold(10.0, f64::max);
    let px = |x: f64| m + x / xmax * (w - 2.0 * m);
    let py = |v: f64, vmax: f64| h - m - v / vmax * (h - 2.0 * m);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/>"#
    );
    let _ = write!(
        s,
        r##"<line x1="{m}" y1="{}" x2="{}" y2="{}" stroke="#333"/><line x1="{m}" y1="{m}" x2="{m}" y2="{}" stroke="#333"/>"##,
        h - m,
        w - m,
        h - m,
        h - m
    );
    for k in 0..=4 {
        let f = f64::from(k) / 4.0;
        let _ = write!(
            s,
            r##"<text x="{}" y="{}" text-anchor="middle">{:.2e}</text><text x="{}" y="{}" text-anchor="end" fill="#1f77b4">{:.0}%</text><text x="{}" y="{}" fill="#d62728">{:.0}</text>"##,
            px(f * xmax),
            h - m + 16.0,
            f * xmax,
            m - 6.0,
            py(f, 1.0) + 4.0,
            f * 100.0,
            w - m + 6.0,
            py(f * smax, smax) + 4.0,
            f * smax
        );
    }
    let line = |vals: Vec<(f64, f64)>, color: &str| {
        let pts: Vec<String> = vals
            .iter()
            .filter(|p| p.1.is_finite())
            .map(|p| format!("{:.1},{:.1}", p.0, p.1))
            .collect();
        format!(
            r#"<polyline fill="none" stroke="{color}" stroke-width="2" points="{}"/>"#,
            pts.join(" ")
        )
    };
    s.push_str(&line(
        rows.iter().map(|r| (px(r.0), py(r.1, 1.0))).collect(),
        "#1f77b4",
    ));
    s.push_str(&line(
        rows.iter().map(|r| (px(r.0), py(r.2, smax))).collect(),
        "#d62728",
    ));
    let _ = write!(
        s,
        r#"<text x="{}" y="20" text-anchor="middle">evaluation: success rate (blue, left) and mean steps of successes (red, right) vs environment steps</text></svg>"#,
        w / 2.0
    );
    Ok(s)
}

//! Progress bars: drawn only where someone watches (a terminal), hidden otherwise, so piped
//! output and logs stay plain lines.

/// A bar of `len` steps in indicatif's `template`, or a hidden one when `show` is false.
pub fn bar(show: bool, len: usize, template: &str) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(len as u64);
    b.set_style(
        indicatif::ProgressStyle::with_template(template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}

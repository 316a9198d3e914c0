//! Studies of the tracer: the paper's experiments reproduced ([`experiment`]), speed against
//! error ([`accuracy`]), time against the object count ([`scaling`]), the farm on a cluster by
//! model ([`cluster`]), and their charts (`chart`, with the `charts` feature).

pub mod accuracy;
#[cfg(feature = "charts")]
pub mod chart;
pub mod cluster;
pub mod experiment;
pub mod scaling;

/// The median of some values (the mean of the middle two for an even count).
pub fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => v[n / 2],
        _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Progress as a run goes: renders done, renders in all, and what is happening.
pub type Progress<'a> = &'a mut dyn FnMut(usize, usize, &str);

//! Spectra of the normal and tangential displacement (Sec. 2.3.4, Fig. 2.14 d/f).
//!
//! Normal and tangential directions are those of the shell at the rotor's
//! position at the start of the window: `e_n = r(t0)/|r(t0)|`, `e_t` is
//! `e_n` turned by +90 degrees. The normal displacement is `r(t) . e_n`, the
//! tangential `r(t) . e_t`, each less its mean: what two fixed probes at that
//! point of the shell would measure. A circular whirl at rate `Omega` shows a
//! peak at `|Omega| / 2 pi` in both; rolling backward whirl shows it at
//! `d/(D - d)` times the spin frequency, above the drive frequency (Eq. 2.1).
//!
//! The amplitude spectrum uses a Hann window over the whole window (any
//! length; `rustfft`) and is one-sided: a sinusoid of amplitude `A` on a bin
//! shows about `A` (the window's coherent gain is divided out).

use crate::record::Sample;
use rustfft::{num_complex::Complex, FftPlanner};

/// Normal and tangential displacement \[m\] of the rotor centre over `window`.
pub fn normal_tangential(window: &[Sample]) -> (Vec<f64>, Vec<f64>) {
    let Some(first) = window.first() else {
        return (Vec::new(), Vec::new());
    };
    let r0 = first.x.hypot(first.y);
    let (c, s) = if r0 > 0.0 {
        (first.x / r0, first.y / r0)
    } else {
        (1.0, 0.0)
    };
    window
        .iter()
        .map(|p| (p.x * c + p.y * s, -p.x * s + p.y * c))
        .unzip()
}

/// Mean sample step of `window` \[s\] (0 for fewer than two samples).
pub fn sample_step(window: &[Sample]) -> f64 {
    if window.len() < 2 {
        0.0
    } else {
        (window[window.len() - 1].t - window[0].t) / (window.len() - 1) as f64
    }
}

/// One-sided amplitude spectrum of `x` sampled every `dt` s: `(frequency Hz,
/// amplitude)` for bins 1 to n/2 (the mean is removed first).
pub fn amplitude_spectrum(x: &[f64], dt: f64) -> Vec<(f64, f64)> {
    let n = x.len();
    if n < 4 || dt <= 0.0 {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let hann = |i: usize| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos();
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, v)| Complex::new((v - mean) * hann(i), 0.0))
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    // Hann coherent gain 1/2; one-sided doubling: amplitude = |X_k| * 2 / (n/2).
    let scale = 4.0 / n as f64;
    (1..=n / 2)
        .map(|k| (k as f64 / (n as f64 * dt), buf[k].norm() * scale))
        .collect()
}

/// The `count` largest local maxima of a spectrum, largest first, at least
/// three bins apart: `(frequency, amplitude)`.
pub fn peaks(spec: &[(f64, f64)], count: usize) -> Vec<(f64, f64)> {
    let mut cand: Vec<usize> = (0..spec.len())
        .filter(|&k| {
            let a = spec[k].1;
            a > 0.0 && (k == 0 || a > spec[k - 1].1) && (k + 1 == spec.len() || a >= spec[k + 1].1)
        })
        .collect();
    cand.sort_by(|&i, &j| spec[j].1.total_cmp(&spec[i].1).then(i.cmp(&j)));
    let mut out: Vec<usize> = Vec::new();
    for k in cand {
        if out.len() == count {
            break;
        }
        if out.iter().all(|&o| o.abs_diff(k) >= 3) {
            out.push(k);
        }
    }
    out.into_iter().map(|k| spec[k]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::synth::record;
    use crate::model::contact::ContactState;
    use std::f64::consts::TAU;

    #[test]
    fn a_sinusoid_peaks_at_its_frequency_with_its_amplitude() {
        // 3 Hz, amplitude 2, plus 11 Hz amplitude 0.5; 50 s at 100 Hz (bins of 0.02 Hz).
        let x: Vec<f64> = (0..5000)
            .map(|i| {
                let t = i as f64 / 100.0;
                2.0 * (TAU * 3.0 * t).sin() + 0.5 * (TAU * 11.0 * t).cos() + 7.0
            })
            .collect();
        let s = amplitude_spectrum(&x, 0.01);
        let p = peaks(&s, 2);
        assert!(
            (p[0].0 - 3.0).abs() < 1e-9 && (p[0].1 - 2.0).abs() < 0.01,
            "{p:?}"
        );
        assert!(
            (p[1].0 - 11.0).abs() < 1e-9 && (p[1].1 - 0.5).abs() < 0.01,
            "{p:?}"
        );
    }

    #[test]
    fn backward_rolling_whirl_peaks_at_the_rolling_frequency() {
        // Spin 1 Hz, whirl -3.87 Hz on a circle: both displacements peak at 3.87 Hz.
        let r = record(
            40.0,
            200.0,
            TAU,
            TAU,
            -3.87 * TAU,
            |_| 0.02,
            |_| ContactState::Slip,
        );
        let (n, t) = normal_tangential(&r);
        let dt = sample_step(&r);
        for x in [n, t] {
            let p = peaks(&amplitude_spectrum(&x, dt), 1);
            assert!((p[0].0 - 3.87).abs() <= 1.0 / 40.0, "{p:?}");
            assert!((p[0].1 - 0.02).abs() < 0.0035, "{p:?}"); // Hann scalloping <= 15%
        }
    }
}

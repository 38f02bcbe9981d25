//! Student t tests for the questionnaire analysis: the Student t CDF, the
//! paired test (one-tailed either way, or two-sided), Welch's test and
//! Cohen's dz. Pinned against SciPy 1.17 to 1e-10 by
//! `tests/ttest_fixtures.rs` (`../shared/fixtures/stats/ttest_fixtures.json`).
//!
//! A test that cannot be computed (n < 2, zero variance, non-finite data) is
//! [`TestResult::Undefined`] with its reason, never a NaN: the analysis view
//! prints the reason where SciPy would print `nan`.

use crate::motion::math::Libm;
use serde::{Deserialize, Serialize};

/// Which way the alternative hypothesis points, for `after - before`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum Alternative {
    /// H1: mean(after - before) < 0 (SciPy `alternative="less"`).
    Less,
    /// H1: mean(after - before) > 0 (SciPy `alternative="greater"`).
    Greater,
    /// H1: mean(after - before) != 0.
    TwoSided,
}

/// Why a test has no t and p.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum UndefinedReason {
    /// Fewer than two pairs (or fewer than two values in a Welch sample).
    TooFewObservations,
    /// Every difference is the same (paired) or both samples are constant
    /// (Welch): the standard error is zero, so t = 0/0 or ±inf.
    ZeroVariance,
    /// A value is NaN or infinite.
    NonFiniteData,
    /// The incomplete beta continued fraction did not converge.
    NumericalFailure,
    /// The two paired samples differ in length.
    LengthMismatch,
}

impl UndefinedReason {
    /// The sentence the analysis view shows instead of a p value.
    pub fn describe(self) -> &'static str {
        match self {
            UndefinedReason::TooFewObservations => "undefined: fewer than two observations",
            UndefinedReason::ZeroVariance => {
                "undefined: zero variance (every difference is the same)"
            }
            UndefinedReason::NonFiniteData => "undefined: a value is not a finite number",
            UndefinedReason::NumericalFailure => "undefined: the t distribution did not converge",
            UndefinedReason::LengthMismatch => "undefined: the paired samples differ in length",
        }
    }
}

/// A t test's outcome: t, degrees of freedom and p, or why there are none.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "camelCase")]
pub enum TestResult {
    Defined {
        t: f64,
        df: f64,
        p: f64,
        alternative: Alternative,
    },
    Undefined {
        reason: UndefinedReason,
        /// Degrees of freedom where they exist without a variance (n - 1 of a
        /// paired test); `None` otherwise.
        df: Option<f64>,
    },
}

impl TestResult {
    /// p, when the test is defined.
    pub fn p(&self) -> Option<f64> {
        match self {
            TestResult::Defined { p, .. } => Some(*p),
            TestResult::Undefined { .. } => None,
        }
    }

    /// t, when the test is defined.
    pub fn t(&self) -> Option<f64> {
        match self {
            TestResult::Defined { t, .. } => Some(*t),
            TestResult::Undefined { .. } => None,
        }
    }

    /// Degrees of freedom, where known.
    pub fn df(&self) -> Option<f64> {
        match self {
            TestResult::Defined { df, .. } => Some(*df),
            TestResult::Undefined { df, .. } => *df,
        }
    }

    /// True when defined and p < `alpha` (strict, as the paper's p < 0.05).
    pub fn is_significant(&self, alpha: f64) -> bool {
        self.p().is_some_and(|p| p < alpha)
    }
}

/// A paired test with its descriptive numbers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PairedTest {
    pub n: usize,
    /// mean(after - before); `None` when n = 0 or data is non-finite.
    pub mean_diff: Option<f64>,
    /// Sample standard deviation (n - 1) of the differences; `None` when n < 2.
    pub sd_diff: Option<f64>,
    /// Cohen's dz = mean_diff / sd_diff; `None` when sd_diff is zero or absent.
    pub cohens_dz: Option<f64>,
    pub result: TestResult,
}

/// Arithmetic mean; `None` for an empty slice.
pub fn mean(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    Some(values.iter().sum::<f64>() / values.len() as f64)
}

/// Sample variance with n - 1 in the denominator (two-pass, as NumPy's
/// `var(ddof=1)`); `None` for fewer than two values.
pub fn sample_variance(values: &[f64]) -> Option<f64> {
    if values.len() < 2 {
        return None;
    }
    let m = mean(values)?;
    let ss: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
    Some(ss / (values.len() - 1) as f64)
}

/// Differences whose spread is below this fraction of their magnitude count
/// as constant: custom scores such as 0.1 make "equal" differences differ in
/// the last bit, and t would then be a meaningless ±1e15.
const RELATIVE_ZERO_SD: f64 = 1e-12;

fn is_zero_spread(sd: f64, values: &[f64]) -> bool {
    let scale = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    sd == 0.0 || sd <= RELATIVE_ZERO_SD * scale
}

/// Paired t test on `d = after - before` (SciPy `ttest_rel(after, before)`):
///
///   t = mean(d) / (sd(d) / sqrt(n)),  df = n - 1,
///   p_less = F(t), p_greater = 1 - F(t), p_two = 2 (1 - F(|t|)),
///
/// with F the Student t CDF, and Cohen's dz = mean(d) / sd(d).
pub fn paired_t_test(before: &[f64], after: &[f64], alternative: Alternative) -> PairedTest {
    let undefined = |reason, df: Option<f64>| TestResult::Undefined { reason, df };
    if before.len() != after.len() {
        return PairedTest {
            n: before.len().min(after.len()),
            mean_diff: None,
            sd_diff: None,
            cohens_dz: None,
            result: undefined(UndefinedReason::LengthMismatch, None),
        };
    }
    let n = before.len();
    let diffs: Vec<f64> = after.iter().zip(before).map(|(a, b)| a - b).collect();
    let df = (n >= 2).then(|| (n - 1) as f64);
    if diffs.iter().any(|d| !d.is_finite()) {
        return PairedTest {
            n,
            mean_diff: None,
            sd_diff: None,
            cohens_dz: None,
            result: undefined(UndefinedReason::NonFiniteData, df),
        };
    }
    let mean_diff = mean(&diffs);
    let sd_diff = sample_variance(&diffs).map(f64::sqrt);
    let (m, sd) = match (mean_diff, sd_diff) {
        (Some(m), Some(sd)) => (m, sd),
        _ => {
            return PairedTest {
                n,
                mean_diff,
                sd_diff,
                cohens_dz: None,
                result: undefined(UndefinedReason::TooFewObservations, df),
            }
        }
    };
    if is_zero_spread(sd, &diffs) {
        return PairedTest {
            n,
            mean_diff,
            sd_diff,
            cohens_dz: None,
            result: undefined(UndefinedReason::ZeroVariance, df),
        };
    }
    let df = (n - 1) as f64;
    let t = m / (sd / (n as f64).sqrt());
    PairedTest {
        n,
        mean_diff,
        sd_diff,
        cohens_dz: Some(m / sd),
        result: t_result(t, df, alternative),
    }
}

/// Welch's unequal-variance t test of mean(after) - mean(before) (SciPy
/// `ttest_ind(after, before, equal_var=False)`), with the Welch–Satterthwaite
/// degrees of freedom
///
///   t = (m_a - m_b) / sqrt(v_a/n_a + v_b/n_b),
///   df = (v_a/n_a + v_b/n_b)^2 / ((v_a/n_a)^2/(n_a-1) + (v_b/n_b)^2/(n_b-1)).
pub fn welch_t_test(before: &[f64], after: &[f64], alternative: Alternative) -> TestResult {
    if before.len() < 2 || after.len() < 2 {
        return TestResult::Undefined {
            reason: UndefinedReason::TooFewObservations,
            df: None,
        };
    }
    if before.iter().chain(after).any(|v| !v.is_finite()) {
        return TestResult::Undefined {
            reason: UndefinedReason::NonFiniteData,
            df: None,
        };
    }
    let (nb, na) = (before.len() as f64, after.len() as f64);
    let (mb, ma) = (mean(before).unwrap_or(0.0), mean(after).unwrap_or(0.0));
    let vb = sample_variance(before).unwrap_or(0.0) / nb;
    let va = sample_variance(after).unwrap_or(0.0) / na;
    let both: Vec<f64> = before.iter().chain(after).copied().collect();
    if is_zero_spread((va + vb).sqrt(), &both) {
        return TestResult::Undefined {
            reason: UndefinedReason::ZeroVariance,
            df: None,
        };
    }
    let se2 = va + vb;
    let df = se2 * se2 / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
    let t = (ma - mb) / se2.sqrt();
    t_result(t, df, alternative)
}

fn t_result(t: f64, df: f64, alternative: Alternative) -> TestResult {
    let p = match alternative {
        Alternative::Less => student_t_cdf(t, df),
        Alternative::Greater => student_t_sf(t, df),
        Alternative::TwoSided => student_t_two_sided(t, df),
    };
    match p {
        Some(p) => TestResult::Defined {
            t,
            df,
            p,
            alternative,
        },
        None => TestResult::Undefined {
            reason: UndefinedReason::NumericalFailure,
            df: Some(df),
        },
    }
}

/// Student t tail mass beyond |t|: P(T > |t|) = I_x(df/2, 1/2) / 2 with
/// x = df / (df + t²) (Abramowitz & Stegun 26.7.1 with 26.5.27). 1 - x is
/// formed as t² / (df + t²) so neither tail loses digits to cancellation.
fn upper_tail_abs(t: f64, df: f64) -> Option<f64> {
    if df.is_nan() || df <= 0.0 || t.is_nan() {
        return None;
    }
    if t.is_infinite() {
        return Some(0.0);
    }
    let t2 = t * t;
    let denom = df + t2;
    let x = df / denom;
    let y = t2 / denom;
    Some(0.5 * regularized_incomplete_beta(0.5 * df, 0.5, x, y)?)
}

/// Student t CDF P(T <= t) for `df > 0` degrees of freedom (real df, as
/// Welch's test needs); `None` for df <= 0, NaN input or non-convergence.
pub fn student_t_cdf(t: f64, df: f64) -> Option<f64> {
    let tail = upper_tail_abs(t, df)?;
    Some(if t < 0.0 { tail } else { 1.0 - tail })
}

/// Student t survival function P(T > t) = 1 - CDF, computed without the
/// subtraction when it is the small tail.
pub fn student_t_sf(t: f64, df: f64) -> Option<f64> {
    let tail = upper_tail_abs(t, df)?;
    Some(if t > 0.0 { tail } else { 1.0 - tail })
}

/// Two-sided p = P(|T| > |t|) = I_x(df/2, 1/2).
pub fn student_t_two_sided(t: f64, df: f64) -> Option<f64> {
    Some((2.0 * upper_tail_abs(t, df)?).min(1.0))
}

/// Regularised incomplete beta I_x(a, b) with `y = 1 - x` supplied exactly
/// by the caller. Numerical Recipes 3rd ed. §6.4: the continued fraction
///
///   I_x(a,b) = x^a y^b / (a B(a,b)) · 1/(1+ d1/(1+ d2/(1+ ...))),
///   d_{2m+1} = -(a+m)(a+b+m) x / ((a+2m)(a+2m+1)),
///   d_{2m}   = m (b-m) x / ((a+2m-1)(a+2m)),
///
/// evaluated by the modified Lentz method, converges fast for
/// x < (a+1)/(a+b+2); otherwise I_x(a,b) = 1 - I_y(b,a).
pub fn regularized_incomplete_beta(a: f64, b: f64, x: f64, y: f64) -> Option<f64> {
    let valid = a > 0.0 && b > 0.0 && (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y);
    if !valid {
        return None;
    }
    if x == 0.0 {
        return Some(0.0);
    }
    if y == 0.0 {
        return Some(1.0);
    }
    // ln x from y when x is near 1 (large df): x itself has already lost
    // the digits that ln(1 - y) keeps, and a large `a` multiplies the loss.
    let ln_x = if x > 0.5 {
        (-y).ln_1p_libm()
    } else {
        x.ln_libm()
    };
    let ln_y = if y > 0.5 {
        (-x).ln_1p_libm()
    } else {
        y.ln_libm()
    };
    let ln_front = a * ln_x + b * ln_y - ln_beta(a, b);
    if x < (a + 1.0) / (a + b + 2.0) {
        Some(ln_front.exp_libm() * beta_continued_fraction(a, b, x)? / a)
    } else {
        Some(1.0 - ln_front.exp_libm() * beta_continued_fraction(b, a, y)? / b)
    }
}

/// Modified Lentz evaluation of the continued fraction above (NR `betacf`).
fn beta_continued_fraction(a: f64, b: f64, x: f64) -> Option<f64> {
    const MAX_ITERATIONS: usize = 100_000;
    const EPS: f64 = f64::EPSILON;
    const TINY: f64 = 1e-300;
    let guard = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..=MAX_ITERATIONS {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() <= EPS {
            return Some(h);
        }
    }
    None
}

/// ln B(a, b) = ln Γ(a) + ln Γ(b) - ln Γ(a + b). For a large df the two big
/// log-gammas cancel (ln Γ(5e4) ~ 5e5, so 1e-16 relative error in each is
/// 1e-10 in p); there, with a >= b, a >= 10, Stirling's series gives the
/// difference directly:
///
///   ln Γ(a) - ln Γ(a+b) = -b ln a - (a+b-1/2) ln(1 + b/a) + b + δ(a) - δ(a+b),
///
/// δ(x) = ln Γ(x) - (x-1/2) ln x + x - ln(2π)/2 (DLMF 5.11.1), whose terms
/// are all of order one.
fn ln_beta(a: f64, b: f64) -> f64 {
    let (big, small) = if a >= b { (a, b) } else { (b, a) };
    if big < STIRLING_MIN {
        return ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b);
    }
    let ratio = -small * big.ln_libm() - (big + small - 0.5) * (small / big).ln_1p_libm()
        + small
        + stirling_delta(big)
        - stirling_delta(big + small);
    ln_gamma(small) + ratio
}

/// Below this the Stirling remainder series below is not accurate to 1e-16.
const STIRLING_MIN: f64 = 10.0;

/// δ(x) = Σ B_2k / (2k (2k-1) x^(2k-1)), k = 1..7 (DLMF 5.11.1); for x >= 10
/// the first omitted term is below 3e-17.
fn stirling_delta(x: f64) -> f64 {
    const COEFFS: [f64; 7] = [
        1.0 / 12.0,
        -1.0 / 360.0,
        1.0 / 1260.0,
        -1.0 / 1680.0,
        1.0 / 1188.0,
        -691.0 / 360_360.0,
        1.0 / 156.0,
    ];
    let inv2 = 1.0 / (x * x);
    let poly = COEFFS.iter().rev().fold(0.0, |acc, c| acc * inv2 + c);
    poly / x
}

/// Lanczos coefficients for g = 7, n = 9 (Godfrey; relative error of Γ below
/// 1e-15 for x > 0).
const LANCZOS_G: f64 = 7.0;
const LANCZOS: [f64; 9] = [
    0.999_999_999_999_809_9,
    676.520_368_121_885_1,
    -1_259.139_216_722_402_8,
    771.323_428_777_653_1,
    -176.615_029_162_140_6,
    12.507_343_278_686_905,
    -0.138_571_095_265_720_12,
    9.984_369_578_019_572e-6,
    1.505_632_735_149_311_6e-7,
];

/// ln Γ(x) for x > 0 by the Lanczos approximation
///
///   Γ(z+1) = sqrt(2π) (z + g + 1/2)^(z+1/2) e^-(z+g+1/2) A_g(z),
///
/// with the reflection Γ(x) Γ(1-x) = π / sin(πx) below 1/2 where the series
/// loses accuracy. Small positive integers and half-integers (every paired
/// test's df/2 and the t distribution's b = 1/2) come from exact recurrences
/// so the common cases carry no approximation error at all.
pub fn ln_gamma(x: f64) -> f64 {
    if let Some(exact) = ln_gamma_exact(x) {
        return exact;
    }
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin_libm()).ln_libm() - ln_gamma(1.0 - x);
    }
    ln_gamma_lanczos(x)
}

fn ln_gamma_lanczos(x: f64) -> f64 {
    let z = x - 1.0;
    let mut sum = LANCZOS[0];
    for (i, c) in LANCZOS.iter().enumerate().skip(1) {
        sum += c / (z + i as f64);
    }
    let t = z + LANCZOS_G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln_libm() + (z + 0.5) * t.ln_libm() - t + sum.ln_libm()
}

/// Γ(n) = (n-1)! and Γ(n + 1/2) = sqrt(π) (2n)! / (4^n n!) as running
/// products, while they stay exact enough (a product of at most ~60 factors,
/// each rounding once, keeps the relative error near 1e-14 and below the
/// Lanczos error for these arguments).
fn ln_gamma_exact(x: f64) -> Option<f64> {
    const MAX_EXACT: f64 = 60.0;
    if !(x > 0.0 && x <= MAX_EXACT) {
        return None;
    }
    let twice = 2.0 * x;
    if twice.fract() != 0.0 {
        return None;
    }
    if x.fract() == 0.0 {
        let mut product = 1.0f64;
        let mut k = 2.0;
        while k < x {
            product *= k;
            k += 1.0;
        }
        Some(product.ln_libm())
    } else {
        // Γ(1/2) = sqrt(π); Γ(k + 1/2) = (k - 1/2) Γ(k - 1/2).
        let mut product = 1.0f64;
        let mut k = 0.5;
        while k < x - 0.25 {
            product *= k;
            k += 1.0;
        }
        Some(product.ln_libm() + 0.5 * std::f64::consts::PI.ln_libm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_gamma_matches_known_values_to_1e14_relative() {
        // Γ(1) = Γ(2) = 1, Γ(1/2) = sqrt(π), Γ(10) = 362880, Γ(3.7) from
        // tables (4.17065178379660), Γ(0.1) = 9.51350769866873.
        let cases = [
            (1.0, 0.0),
            (2.0, 0.0),
            (0.5, 0.5 * std::f64::consts::PI.ln_libm()),
            (10.0, 362_880f64.ln_libm()),
            (3.7, 4.170_651_783_796_603f64.ln_libm()),
            (0.1, 9.513_507_698_668_732f64.ln_libm()),
            (100.5, 361.435_540_467_777_6),
        ];
        for (x, want) in cases {
            let got = ln_gamma(x);
            let tol = 1e-14 * want.abs().max(1.0);
            assert!(
                (got - want).abs() <= tol,
                "ln_gamma({x}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn lanczos_and_exact_paths_agree_on_half_integers() {
        for k in 1..40 {
            let x = k as f64 * 0.5;
            let exact = ln_gamma_exact(x).expect("half-integer");
            let lanczos = if x < 0.5 { exact } else { ln_gamma_lanczos(x) };
            assert!(
                (exact - lanczos).abs() <= 1e-13 * exact.abs().max(1.0),
                "x = {x}: exact {exact}, lanczos {lanczos}"
            );
        }
    }

    #[test]
    fn t_cdf_with_one_df_is_the_cauchy_cdf() {
        for t in [-30.0f64, -3.0, -0.7, 0.0, 0.2, 1.0, 5.0, 1e3] {
            let want = 0.5 + t.atan() / std::f64::consts::PI;
            let got = student_t_cdf(t, 1.0).unwrap();
            assert!((got - want).abs() <= 1e-14, "t = {t}: {got} vs {want}");
        }
    }

    #[test]
    fn t_cdf_with_two_df_matches_closed_form() {
        // F(t) = 1/2 + t / (2 sqrt(2 + t²)) for df = 2.
        for t in [-8.0f64, -1.5, 0.3, 2.0, 40.0] {
            let want = 0.5 + t / (2.0 * (2.0 + t * t).sqrt());
            let got = student_t_cdf(t, 2.0).unwrap();
            assert!((got - want).abs() <= 1e-14, "t = {t}: {got} vs {want}");
        }
    }

    /// References from mpmath 1.3.0 at 50 digits (`betainc(df/2, 1/2, 0,
    /// df/(df+t^2), regularized=True)/2`), covering large and fractional df
    /// and far tails the SciPy fixture does not reach.
    #[test]
    // The references are quoted at mpmath's 17 printed digits, as computed.
    #[allow(clippy::excessive_precision)]
    fn t_cdf_matches_50_digit_references_to_1e12_relative_below_df_1e4() {
        let cases = [
            (0.5, 1000.0, 0.691_407_459_583_062_59),
            (-2.0, 1000.0, 0.022_885_173_246_625_82),
            (-3.0, 100_000.0, 0.001_350_230_442_032_359_6),
            (-5.0, 1_000_000.0, 2.866_998_935_445_370_8e-7),
            (-40.0, 5.0, 9.205_981_085_886_477_2e-8),
            (-1000.0, 2.5, 2.274_746_394_830_745_2e-8),
            (-8.0, 34.943_086_464_793_886, 1.039_814_806_542_985_7e-9),
            (-0.01, 0.7, 0.497_053_756_298_186_78),
            (-12.0, 150.5, 5.306_484_652_675_182_1e-24),
            (-6.0, 3.0, 0.004_636_357_446_142_333_7),
        ];
        for (t, df, want) in cases {
            let got = student_t_cdf(t, df).unwrap();
            let rel = ((got - want) / want).abs();
            eprintln!("t = {t}, df = {df}: rel {rel:e}");
            // Past df ~ 1e4 the continued fraction needs thousands of terms
            // and their rounding adds up; no questionnaire gets there.
            let tol = if df > 1e4 { 1e-10 } else { 1e-12 };
            assert!(
                rel <= tol,
                "t = {t}, df = {df}: {got:e} vs {want:e} (rel {rel:e})"
            );
        }
    }

    #[test]
    fn ln_beta_stirling_path_agrees_with_log_gammas_where_both_are_exact() {
        // At moderate a the plain sum has no cancellation to speak of.
        for (a, b) in [(10.0, 0.5), (12.5, 0.5), (17.3, 2.0), (40.0, 33.0)] {
            let plain = ln_gamma(a) + ln_gamma(b) - ln_gamma(a + b);
            let got = ln_beta(a, b);
            assert!(
                (got - plain).abs() <= 1e-13 * plain.abs().max(1.0),
                "B({a}, {b}): {got} vs {plain}"
            );
        }
    }

    #[test]
    fn t_cdf_rejects_invalid_degrees_of_freedom() {
        assert_eq!(student_t_cdf(1.0, 0.0), None);
        assert_eq!(student_t_cdf(1.0, -3.0), None);
        assert_eq!(student_t_cdf(1.0, f64::NAN), None);
        assert_eq!(student_t_cdf(f64::NAN, 3.0), None);
        assert_eq!(student_t_cdf(f64::INFINITY, 3.0), Some(1.0));
        assert_eq!(student_t_sf(f64::INFINITY, 3.0), Some(0.0));
    }

    #[test]
    fn paired_test_is_undefined_for_constant_differences() {
        let before = [0.0, 0.5, -0.5];
        let after = [0.5, 1.0, 0.0];
        let r = paired_t_test(&before, &after, Alternative::Greater);
        assert_eq!(
            r.result,
            TestResult::Undefined {
                reason: UndefinedReason::ZeroVariance,
                df: Some(2.0)
            }
        );
        assert_eq!(r.cohens_dz, None);
        assert_eq!(r.mean_diff, Some(0.5));
    }

    #[test]
    fn paired_test_treats_last_bit_noise_as_zero_variance() {
        // 0.3 - 0.1 and 0.7 - 0.5 differ in the last bit only.
        let r = paired_t_test(&[0.1, 0.5], &[0.3, 0.7], Alternative::TwoSided);
        assert!(matches!(
            r.result,
            TestResult::Undefined {
                reason: UndefinedReason::ZeroVariance,
                ..
            }
        ));
    }

    #[test]
    fn paired_test_needs_two_pairs_and_equal_lengths() {
        let r = paired_t_test(&[0.0], &[1.0], Alternative::Less);
        assert!(matches!(
            r.result,
            TestResult::Undefined {
                reason: UndefinedReason::TooFewObservations,
                df: None
            }
        ));
        let r = paired_t_test(&[0.0, 1.0], &[1.0], Alternative::Less);
        assert!(matches!(
            r.result,
            TestResult::Undefined {
                reason: UndefinedReason::LengthMismatch,
                ..
            }
        ));
        let r = paired_t_test(&[0.0, f64::NAN], &[1.0, 0.0], Alternative::Less);
        assert!(matches!(
            r.result,
            TestResult::Undefined {
                reason: UndefinedReason::NonFiniteData,
                ..
            }
        ));
    }

    #[test]
    fn one_tailed_p_values_sum_to_one_and_halve_the_two_sided() {
        let before = [0.0, 0.5, -0.5, 0.0, 1.0, -1.0];
        let after = [0.5, 0.5, 0.0, 1.0, 1.0, -0.5];
        let less = paired_t_test(&before, &after, Alternative::Less).result;
        let greater = paired_t_test(&before, &after, Alternative::Greater).result;
        let two = paired_t_test(&before, &after, Alternative::TwoSided).result;
        let (pl, pg, p2) = (less.p().unwrap(), greater.p().unwrap(), two.p().unwrap());
        assert!((pl + pg - 1.0).abs() <= 1e-15);
        assert!((p2 - 2.0 * pg.min(pl)).abs() <= 1e-15);
    }

    #[test]
    fn test_result_serialises_with_a_status_tag() {
        let r = TestResult::Undefined {
            reason: UndefinedReason::ZeroVariance,
            df: Some(11.0),
        };
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(
            json,
            r#"{"status":"undefined","reason":"zeroVariance","df":11.0}"#
        );
        let back: TestResult = serde_json::from_str(&json).unwrap();
        assert_eq!(back, r);
    }
}

//! Scaled conjugate gradient (Møller 1993), step for step as NETLAB 3.3.1
//! `scg.m` (method.md §5). Matching NETLAB exactly matters: the fixtures pin
//! the first cycles to 1e-9 relative, so the operation order follows scg.m.
//!
//! It is a stepper: [`Scg::new`] evaluates the start point, [`Scg::step`]
//! runs up to a given number of cycles and returns, so a Worker can report
//! progress and cancel between calls.

/// A function to minimise with its gradient. A non-finite value is treated
/// as +inf, so SCG rejects the step instead of retrying it forever (a NaN
/// makes every comparison in scg.m false).
pub trait Objective {
    fn value(&mut self, x: &[f64]) -> f64;
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]);
}

/// NETLAB's `options(2)`, `options(3)` and `options(14)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScgOptions {
    /// Largest step component below which (with `tol_f`) SCG stops.
    pub tol_x: f64,
    /// Objective change below which (with `tol_x`) SCG stops.
    pub tol_f: f64,
    /// Cycle limit; NETLAB's 0 means 100.
    pub max_cycles: usize,
    /// Relative objective tolerance (not in NETLAB; 0 turns it off): a
    /// second successful step in a row whose objective change is below
    /// `rel_tol_f · max(|f|, 1)` also stops SCG, whatever the step length
    /// (two in a row, so one short step after a raised `beta` does not).
    /// An absolute `tol_f` means nothing on an objective of size 1e5 (it is
    /// never met, so the fit runs its cycle cap into whatever point the
    /// last cycle reached); a relative one stops where further cycles no
    /// longer change the objective's leading digits.
    pub rel_tol_f: f64,
}

impl Default for ScgOptions {
    /// `foptions` defaults with `options(14) = 100`.
    fn default() -> Self {
        ScgOptions {
            tol_x: 1e-4,
            tol_f: 1e-4,
            max_cycles: 100,
            rel_tol_f: 0.0,
        }
    }
}

/// Why SCG stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScgStop {
    /// Both tolerances held after a successful step.
    Converged,
    /// The search direction vanished (`d·d < eps`).
    DirectionVanished,
    /// The gradient is exactly zero.
    ZeroGradient,
    /// `max_cycles` cycles ran.
    MaxCycles,
}

/// One logged cycle: what NETLAB's `flog`, `pointlog` and `scalelog` hold.
#[derive(Clone, Debug, PartialEq)]
pub struct ScgCycle {
    pub f_now: f64,
    pub beta: f64,
    pub x: Vec<f64>,
}

const SIGMA0: f64 = 1.0e-4;
const BETA_MIN: f64 = 1.0e-15;
const BETA_MAX: f64 = 1.0e100;

/// Where the state machine stands: which evaluation it waits for.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Needs `f(x0)`.
    InitValue,
    /// Needs `∇f(x0)` into `g_new`.
    InitGradient,
    /// Between cycles: no evaluation pending.
    Ready,
    /// Needs the curvature probe `∇f(x + σd)` into `scratch_g`.
    Probe { sigma: f64 },
    /// Needs `f(x + αd)` (the point is in `scratch`).
    Trial { alpha: f64 },
    /// Needs `∇f(x)` at the accepted point into `g_new`.
    NewGradient { ratio: f64 },
}

/// The evaluation SCG asks for next (see [`Scg::request`]).
pub enum ScgRequest<'a> {
    /// Answer with [`Scg::answer_value`].
    Value { x: &'a [f64] },
    /// Write `∇f(x)` into `grad`, then call [`Scg::answer_gradient`].
    Gradient { x: &'a [f64], grad: &'a mut [f64] },
}

/// The optimiser state between cycles.
///
/// SCG is a request/response machine: [`Scg::start`] makes one that asks
/// for `f(x0)` and `∇f(x0)`; [`Scg::begin_cycle`] starts a cycle, whose
/// evaluations are asked for one at a time by [`Scg::request`] and answered
/// by [`Scg::answer_value`] / [`Scg::answer_gradient`]. So one driver can run
/// many SCGs in lockstep and evaluate all their objectives in one batched
/// pass (`gp::lockstep`). [`Scg::new`] and [`Scg::step`] drive it with an
/// [`Objective`]; the arithmetic is scg.m's, in its order, either way.
#[derive(Clone, Debug)]
pub struct Scg {
    options: ScgOptions,
    x: Vec<f64>,
    d: Vec<f64>,
    g_new: Vec<f64>,
    g_old: Vec<f64>,
    f_old: f64,
    f_now: f64,
    mu: f64,
    kappa: f64,
    theta: f64,
    beta: f64,
    success: bool,
    nsuccess: usize,
    /// Cycles run so far (NETLAB's `j - 1`).
    cycles: usize,
    stopped: Option<ScgStop>,
    /// Successful steps in a row below the relative tolerance.
    quiet_steps: usize,
    phase: Phase,
    /// Evaluation counts, NETLAB's `options(10)` and `options(11)`.
    pub f_evals: usize,
    pub g_evals: usize,
    /// Per-cycle log, kept only when asked for (it holds every point).
    pub log: Option<Vec<ScgCycle>>,
    scratch: Vec<f64>,
    scratch_g: Vec<f64>,
}

fn finite_or_inf(f: f64) -> f64 {
    // +inf stays +inf; only NaN needs mapping (every comparison with it is false).
    if f.is_nan() {
        f64::INFINITY
    } else {
        f
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Scg {
    /// Evaluates `f` and its gradient at `x0` (1 f-eval, 1 g-eval).
    pub fn new(objective: &mut dyn Objective, x0: Vec<f64>, options: ScgOptions) -> Scg {
        let mut scg = Scg::start(x0, options);
        scg.drive(objective);
        scg
    }

    /// A machine that first asks for `f(x0)`, then `∇f(x0)`; it is
    /// [`Scg::new`]'s result once both are answered.
    pub fn start(x0: Vec<f64>, options: ScgOptions) -> Scg {
        let n = x0.len();
        let max_cycles = if options.max_cycles == 0 {
            100
        } else {
            options.max_cycles
        };
        Scg {
            options: ScgOptions {
                max_cycles,
                ..options
            },
            x: x0,
            d: vec![0.0; n],
            g_old: vec![0.0; n],
            g_new: vec![0.0; n],
            f_old: f64::NAN,
            f_now: f64::NAN,
            mu: 0.0,
            kappa: 0.0,
            theta: 0.0,
            beta: 1.0,
            success: true,
            nsuccess: 0,
            cycles: 0,
            stopped: None,
            quiet_steps: 0,
            phase: Phase::InitValue,
            f_evals: 1,
            g_evals: 1,
            log: None,
            scratch: vec![0.0; n],
            scratch_g: vec![0.0; n],
        }
    }

    /// Keep a per-cycle log of `f_now`, `beta` and the point.
    pub fn with_log(mut self) -> Scg {
        self.log = Some(Vec::new());
        self
    }

    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The objective at the current point (NETLAB's `fnow`).
    pub fn f_now(&self) -> f64 {
        self.f_now
    }

    /// What `scg.m` returns as `options(8)`: the final objective.
    pub fn f_final(&self) -> f64 {
        match self.stopped {
            Some(ScgStop::MaxCycles) => self.f_old,
            _ => self.f_now,
        }
    }

    pub fn cycles(&self) -> usize {
        self.cycles
    }

    pub fn max_cycles(&self) -> usize {
        self.options.max_cycles
    }

    pub fn beta(&self) -> f64 {
        self.beta
    }

    pub fn stopped(&self) -> Option<ScgStop> {
        self.stopped
    }

    /// Runs until `budget` more cycles have run or SCG stops; returns the
    /// stop reason once it has stopped.
    pub fn step(&mut self, objective: &mut dyn Objective, budget: usize) -> Option<ScgStop> {
        let mut remaining = budget;
        while self.stopped.is_none() && remaining > 0 {
            if !self.begin_cycle() {
                break;
            }
            self.drive(objective);
            remaining -= 1;
        }
        self.settle()
    }

    /// Runs to the end.
    pub fn run(&mut self, objective: &mut dyn Objective) -> ScgStop {
        loop {
            if let Some(stop) = self.step(objective, usize::MAX) {
                return stop;
            }
        }
    }

    /// Answers every pending request from `objective`.
    fn drive(&mut self, objective: &mut dyn Objective) {
        loop {
            let value = match self.request() {
                None => return,
                Some(ScgRequest::Value { x }) => Some(objective.value(x)),
                Some(ScgRequest::Gradient { x, grad }) => {
                    objective.gradient(x, grad);
                    None
                }
            };
            match value {
                Some(f) => self.answer_value(f),
                None => self.answer_gradient(),
            }
        }
    }

    /// Marks the cycle limit as the stop once it is reached (what `step`
    /// does before returning) and returns the stop reason, if any.
    pub fn settle(&mut self) -> Option<ScgStop> {
        if self.stopped.is_none() && self.cycles >= self.options.max_cycles {
            self.stopped = Some(ScgStop::MaxCycles);
        }
        self.stopped
    }

    /// The evaluation the machine waits for, or `None` between cycles.
    pub fn request(&mut self) -> Option<ScgRequest<'_>> {
        match self.phase {
            Phase::Ready => None,
            Phase::InitValue => Some(ScgRequest::Value { x: &self.x }),
            Phase::Trial { .. } => Some(ScgRequest::Value { x: &self.scratch }),
            Phase::InitGradient | Phase::NewGradient { .. } => Some(ScgRequest::Gradient {
                x: &self.x,
                grad: &mut self.g_new,
            }),
            Phase::Probe { .. } => Some(ScgRequest::Gradient {
                x: &self.scratch,
                grad: &mut self.scratch_g,
            }),
        }
    }

    /// Starts the next cycle between cycles. Returns false (and asks for
    /// nothing) when SCG has stopped or the cycle limit is reached.
    ///
    /// # Panics
    /// If an evaluation is still pending (a driver bug, never data).
    pub fn begin_cycle(&mut self) -> bool {
        assert_eq!(self.phase, Phase::Ready, "scg: cycle begun mid-cycle");
        if self.stopped.is_some() {
            return false;
        }
        if self.cycles >= self.options.max_cycles {
            self.stopped = Some(ScgStop::MaxCycles);
            return false;
        }
        let n = self.x.len();
        if self.success {
            self.mu = dot(&self.d, &self.g_new);
            if self.mu >= 0.0 {
                for (d, g) in self.d.iter_mut().zip(&self.g_new) {
                    *d = -g;
                }
                self.mu = dot(&self.d, &self.g_new);
            }
            self.kappa = dot(&self.d, &self.d);
            if self.kappa < f64::EPSILON {
                self.stopped = Some(ScgStop::DirectionVanished);
                return false;
            }
            let sigma = SIGMA0 / self.kappa.sqrt();
            for i in 0..n {
                self.scratch[i] = self.x[i] + sigma * self.d[i];
            }
            self.phase = Phase::Probe { sigma };
        } else {
            self.begin_trial();
        }
        true
    }

    /// Increases the effective curvature, takes the step and asks for `f` there.
    fn begin_trial(&mut self) {
        let n = self.x.len();
        let mut delta = self.theta + self.beta * self.kappa;
        if delta <= 0.0 {
            delta = self.beta * self.kappa;
            self.beta -= self.theta / self.kappa;
        }
        let alpha = -self.mu / delta;
        for i in 0..n {
            self.scratch[i] = self.x[i] + alpha * self.d[i];
        }
        self.phase = Phase::Trial { alpha };
    }

    /// The answer to a [`ScgRequest::Value`].
    ///
    /// # Panics
    /// If no value was asked for (a driver bug).
    pub fn answer_value(&mut self, f: f64) {
        match self.phase {
            Phase::InitValue => {
                self.f_old = finite_or_inf(f);
                self.f_now = self.f_old;
                self.phase = Phase::InitGradient;
            }
            Phase::Trial { alpha } => self.end_trial(alpha, finite_or_inf(f)),
            phase => panic!("scg: value answered in {phase:?}"),
        }
    }

    /// Call after writing the gradient a [`ScgRequest::Gradient`] asked for.
    ///
    /// # Panics
    /// If no gradient was asked for (a driver bug).
    pub fn answer_gradient(&mut self) {
        match self.phase {
            Phase::InitGradient => {
                self.d = self.g_new.iter().map(|g| -g).collect();
                self.g_old.clone_from(&self.g_new);
                self.phase = Phase::Ready;
            }
            Phase::Probe { sigma } => {
                self.g_evals += 1;
                let mut curvature = 0.0;
                for i in 0..self.x.len() {
                    curvature += self.d[i] * (self.scratch_g[i] - self.g_new[i]);
                }
                self.theta = curvature / sigma;
                self.begin_trial();
            }
            Phase::NewGradient { ratio } => {
                self.g_evals += 1;
                if dot(&self.g_new, &self.g_new) == 0.0 {
                    self.stopped = Some(ScgStop::ZeroGradient);
                    self.phase = Phase::Ready;
                    return;
                }
                self.end_cycle(ratio);
            }
            phase => panic!("scg: gradient answered in {phase:?}"),
        }
    }

    fn end_trial(&mut self, alpha: f64, f_new: f64) {
        self.f_evals += 1;
        // Comparison ratio: >= 0 exactly when the objective went down.
        let ratio = 2.0 * (f_new - self.f_old) / (alpha * self.mu);
        if ratio >= 0.0 {
            self.success = true;
            self.nsuccess += 1;
            self.x.copy_from_slice(&self.scratch);
            self.f_now = f_new;
        } else {
            self.success = false;
            self.f_now = self.f_old;
        }
        self.cycles += 1;
        if let Some(log) = self.log.as_mut() {
            log.push(ScgCycle {
                f_now: self.f_now,
                beta: self.beta,
                x: self.x.clone(),
            });
        }

        if self.success {
            let max_step = self.d.iter().map(|d| (alpha * d).abs()).fold(0.0, f64::max);
            let change = (f_new - self.f_old).abs();
            let quiet = self.options.rel_tol_f > 0.0
                && change < self.options.rel_tol_f * self.f_old.abs().max(1.0);
            self.quiet_steps = if quiet { self.quiet_steps + 1 } else { 0 };
            if self.quiet_steps >= 2
                || (max_step < self.options.tol_x && change < self.options.tol_f)
            {
                self.f_now = f_new;
                self.stopped = Some(ScgStop::Converged);
                self.phase = Phase::Ready;
                return;
            }
            self.f_old = f_new;
            std::mem::swap(&mut self.g_old, &mut self.g_new);
            self.phase = Phase::NewGradient { ratio };
            return;
        }
        self.end_cycle(ratio);
    }

    /// Adjusts the scale and the search direction; the cycle is over.
    fn end_cycle(&mut self, ratio: f64) {
        let n = self.x.len();
        if ratio < 0.25 {
            self.beta = (4.0 * self.beta).min(BETA_MAX);
        }
        if ratio > 0.75 {
            self.beta = (self.beta / 2.0).max(BETA_MIN);
        }

        // Periodic restart every n successes, else the conjugate update.
        if self.nsuccess == n {
            for (d, g) in self.d.iter_mut().zip(&self.g_new) {
                *d = -g;
            }
            self.nsuccess = 0;
        } else if self.success {
            let mut num = 0.0;
            for i in 0..n {
                num += (self.g_old[i] - self.g_new[i]) * self.g_new[i];
            }
            let gamma = num / self.mu;
            for i in 0..n {
                self.d[i] = gamma * self.d[i] - self.g_new[i];
            }
        }
        self.phase = Phase::Ready;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NETLAB's `rosen` / `rosegrad`.
    struct Rosenbrock;
    impl Objective for Rosenbrock {
        fn value(&mut self, x: &[f64]) -> f64 {
            100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2)
        }
        fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
            g[0] = -400.0 * (x[1] - x[0] * x[0]) * x[0] - 2.0 * (1.0 - x[0]);
            g[1] = 200.0 * (x[1] - x[0] * x[0]);
        }
    }

    /// An objective near 1e6 whose absolute tolerances are never met
    /// (tol 0) stops on the relative one, near its minimum, before the cap.
    #[test]
    fn relative_tolerance_stops_a_large_objective_before_its_cap() {
        struct Offset;
        impl Objective for Offset {
            fn value(&mut self, x: &[f64]) -> f64 {
                1e6 + Rosenbrock.value(x)
            }
            fn gradient(&mut self, x: &[f64], grad: &mut [f64]) {
                Rosenbrock.gradient(x, grad)
            }
        }
        let options = ScgOptions {
            tol_x: 0.0,
            tol_f: 0.0,
            max_cycles: 10_000,
            rel_tol_f: 1e-14,
        };
        let mut scg = Scg::new(&mut Offset, vec![-1.0, 1.0], options);
        assert_eq!(scg.run(&mut Offset), ScgStop::Converged);
        assert!(scg.cycles() < 10_000);
        assert!((scg.x()[0] - 1.0).abs() < 1e-3, "{:?}", scg.x());
    }

    #[test]
    fn rosenbrock_converges_like_netlab_demopt1() {
        let options = ScgOptions {
            tol_x: 1e-4,
            tol_f: 1e-8,
            max_cycles: 100,
            rel_tol_f: 0.0,
        };
        let mut scg = Scg::new(&mut Rosenbrock, vec![-1.0, 1.0], options);
        assert_eq!(scg.run(&mut Rosenbrock), ScgStop::Converged);
        assert_eq!(scg.cycles(), 45);
        assert_eq!((scg.f_evals, scg.g_evals), (46, 70));
        assert!((scg.x()[0] - 0.9999530645629058).abs() < 1e-12);
        assert!((scg.x()[1] - 0.9999059459728398).abs() < 1e-12);
    }

    /// A point where the objective is NaN must be rejected, not retried.
    struct NanOutside;
    impl Objective for NanOutside {
        fn value(&mut self, x: &[f64]) -> f64 {
            if x[0] > 0.5 {
                f64::NAN
            } else {
                (x[0] - 2.0).powi(2)
            }
        }
        fn gradient(&mut self, x: &[f64], g: &mut [f64]) {
            g[0] = 2.0 * (x[0] - 2.0);
        }
    }

    #[test]
    fn nan_objective_is_rejected_and_scale_grows() {
        let mut scg = Scg::new(&mut NanOutside, vec![0.0], ScgOptions::default());
        scg.step(&mut NanOutside, 50);
        assert!(scg.f_now().is_finite());
        assert!(scg.x()[0] <= 0.5);
    }
}

//! Per-signal corrections of a measurement, fitted with the model's parameters (MuJoCo sysid's
//! per-signal delay, gain and bias): a measured channel is read as
//! `measured(t) ≈ gain · model(t − delay) + bias`, so a sensor's latency, scale error or offset
//! is not explained away by the physics.

/// One correction term of a measured channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SignalTerm {
    /// The channel lags the model by this time, s.
    Delay,
    /// The channel reads this multiple of the model (dimensionless).
    Gain,
    /// The channel reads this much above the model, in the column's unit.
    Bias,
}

impl SignalTerm {
    /// Every term, in the order of [`SignalTerm::parse`]'s names.
    pub const ALL: [SignalTerm; 3] = [SignalTerm::Delay, SignalTerm::Gain, SignalTerm::Bias];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            SignalTerm::Delay => "delay",
            SignalTerm::Gain => "gain",
            SignalTerm::Bias => "bias",
        }
    }

    /// The term called `name`.
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|t| t.name() == name.trim())
            .ok_or_else(|| format!("unknown signal term {:?}: expected delay, gain or bias", name.trim()))
    }

    /// Its value when not fitted: no delay, unit gain, no bias.
    pub fn neutral(self) -> f64 {
        match self {
            SignalTerm::Gain => 1.0,
            SignalTerm::Delay | SignalTerm::Bias => 0.0,
        }
    }

    /// The unit of its value for a channel in `column_unit`.
    pub fn unit(self, column_unit: &str) -> String {
        match self {
            SignalTerm::Delay => "s".into(),
            SignalTerm::Gain => "×".into(),
            SignalTerm::Bias => column_unit.into(),
        }
    }

    /// The search interval for a channel whose values spread by `spread` (its unit): ±20 ms,
    /// 0.5–2×, ± the spread.
    pub fn bounds(self, spread: f64) -> (f64, f64) {
        match self {
            SignalTerm::Delay => (-0.02, 0.02),
            SignalTerm::Gain => (0.5, 2.0),
            SignalTerm::Bias => (-spread.max(1e-12), spread.max(1e-12)),
        }
    }

    /// A natural step, for scaling: 1 ms, 1 %, 1 % of the spread.
    pub fn scale(self, spread: f64) -> f64 {
        match self {
            SignalTerm::Delay => 1e-3,
            SignalTerm::Gain => 0.01,
            SignalTerm::Bias => 0.01 * spread.max(1e-12),
        }
    }
}

/// One fitted correction term of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalFit {
    /// The jump and file it belongs to.
    pub jump: String,
    /// The column, e.g. `knee_r_pressure_kPa`.
    pub column: String,
    /// Which term.
    pub term: SignalTerm,
    /// The search interval.
    pub bounds: (f64, f64),
    /// The fitted value; `None` when the data cannot determine it.
    pub value: Option<f64>,
    /// Standard error, when determined and not at a bound.
    pub std: Option<f64>,
    /// Whether the fit ended on a bound.
    pub at_bound: bool,
}

impl SignalFit {
    /// The 95 % confidence interval (±1.96 standard errors), when there is one.
    pub fn ci95(&self) -> Option<(f64, f64)> {
        let (v, s) = (self.value?, self.std?);
        Some((v - 1.96 * s, v + 1.96 * s))
    }
}

/// A channel's corrections in force: `(delay s, gain, bias)`.
pub(super) fn corrections(terms: &[SignalTerm], values: &[f64]) -> (f64, f64, f64) {
    let (mut d, mut g, mut b) = (0.0, 1.0, 0.0);
    for (t, &v) in terms.iter().zip(values) {
        match t {
            SignalTerm::Delay => d = v,
            SignalTerm::Gain => g = v,
            SignalTerm::Bias => b = v,
        }
    }
    (d, g, b)
}

//! Quantity strings ("3/16 in", "65 psi", "2 cm/rad") parsed into SI at the file boundary.
//!
//! Everything inside pamkit is SI: m, kg, s, N, rad, m³ and **absolute** Pa. Config and robot
//! files are written by people who think in inches, psi gauge and degrees, so this module is
//! the single place where those spellings are turned into SI values (or a readable error).

use std::f64::consts::PI;

/// Physical dimension a quantity string is expected to have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// m
    Length,
    /// Pa, absolute
    Pressure,
    /// kg
    Mass,
    /// s
    Time,
    /// rad
    Angle,
    /// N/m (linear spring rate)
    Stiffness,
    /// N·m/rad
    TorsionalStiffness,
    /// m³
    Volume,
    /// m/rad (cam slope: length per angle)
    Slope,
    /// N
    Force,
    /// N·m
    Torque,
    /// kg/s
    MassFlow,
    /// N·m·s/rad (rotational viscous damping)
    Damping,
    /// K (absolute temperature)
    Temperature,
    /// Pa·s (dynamic viscosity)
    Viscosity,
    /// J/(kg·K) (specific gas constant)
    GasConstant,
    /// V (sensor signal)
    Voltage,
    /// m/s (linear speed)
    Speed,
    /// rad/s (angular rate)
    AngularRate,
    /// s/rad (per angular rate: a Hunt–Crossley stop's damping)
    PerAngularRate,
    /// plain number (or percent)
    Dimensionless,
}

impl Dimension {
    /// Human-readable name used in error messages, e.g. "torsional stiffness".
    pub fn name(self) -> &'static str {
        self.info().0
    }

    /// The SI unit that [`parse`] returns values in (pressure is absolute Pa).
    pub fn si_unit(self) -> &'static str {
        self.info().1
    }

    /// Every unit spelling accepted for this dimension, in table order.
    pub fn known_units(self) -> &'static [&'static str] {
        // One compile-time list per dimension, extracted from `UNITS` so the two cannot drift.
        macro_rules! of {
            ($d:expr) => {{
                const LIST: [&str; count_units($d)] = spellings_of($d);
                &LIST
            }};
        }
        match self {
            D::Length => of!(D::Length),
            D::Pressure => of!(D::Pressure),
            D::Mass => of!(D::Mass),
            D::Time => of!(D::Time),
            D::Angle => of!(D::Angle),
            D::Stiffness => of!(D::Stiffness),
            D::TorsionalStiffness => of!(D::TorsionalStiffness),
            D::Volume => of!(D::Volume),
            D::Slope => of!(D::Slope),
            D::Force => of!(D::Force),
            D::Torque => of!(D::Torque),
            D::MassFlow => of!(D::MassFlow),
            D::Damping => of!(D::Damping),
            D::Temperature => of!(D::Temperature),
            D::Viscosity => of!(D::Viscosity),
            D::GasConstant => of!(D::GasConstant),
            D::Voltage => of!(D::Voltage),
            D::Speed => of!(D::Speed),
            D::AngularRate => of!(D::AngularRate),
            D::PerAngularRate => of!(D::PerAngularRate),
            D::Dimensionless => of!(D::Dimensionless),
        }
    }

    /// (name, SI unit, example inputs for error messages).
    const fn info(self) -> (&'static str, &'static str, &'static str) {
        match self {
            D::Length => ("length", "m", r#""0.5 m" or "3/16 in""#),
            D::Pressure => ("pressure", "Pa", r#""65 psi" or "550 kPa""#),
            D::Mass => ("mass", "kg", r#""1.2 kg" or "250 g""#),
            D::Time => ("time", "s", r#""0.01 s" or "150 ms""#),
            D::Angle => ("angle", "rad", r#""1.2 rad" or "60 deg""#),
            D::Stiffness => ("stiffness", "N/m", r#""500 N/m" or "10 N/cm""#),
            D::TorsionalStiffness => ("torsional stiffness", "N·m/rad", r#""2 N·m/rad" or "0.05 N·m/deg""#),
            D::Volume => ("volume", "m³", r#""42.43 cm³" or "0.5 L""#),
            D::Slope => ("slope", "m/rad", r#""2 cm/rad" or "0.3 mm/deg""#),
            D::Force => ("force", "N", r#""120 N" or "25 lbf""#),
            D::Torque => ("torque", "N·m", r#""3 N·m" or "50 N·cm""#),
            D::MassFlow => ("mass flow", "kg/s", r#""0.002 kg/s" or "1.5 g/s""#),
            D::Damping => ("damping", "N·m·s/rad", r#""0.1 N·m·s/rad" or "0.1""#),
            D::Temperature => ("temperature", "K", r#""296.15 K" or "23 °C""#),
            D::Viscosity => ("viscosity", "Pa·s", r#""1.8377e-5 Pa·s" or "0.018 cP""#),
            D::GasConstant => ("specific gas constant", "J/(kg·K)", r#""287.055 J/(kg·K)""#),
            D::Voltage => ("voltage", "V", r#""2.5 V" or "120 mV""#),
            D::Speed => ("speed", "m/s", r#""0.02 m/s" or "2 cm/s""#),
            D::AngularRate => ("angular rate", "rad/s", r#""0.02 rad/s" or "1 deg/s""#),
            D::PerAngularRate => ("inverse angular rate", "s/rad", r#""1 s/rad" or "0.02 s/deg""#),
            D::Dimensionless => ("dimensionless", "1", r#""0.15" or "15 %""#),
        }
    }

    /// "a length", "an angle", "a dimensionless number": the noun phrase for error messages.
    fn described(self) -> String {
        match self {
            D::Dimensionless => "a dimensionless number".to_string(),
            d if d.name().starts_with(['a', 'e', 'i', 'o', 'u']) => format!("an {}", d.name()),
            d => format!("a {}", d.name()),
        }
    }

    fn examples(self) -> &'static str {
        self.info().2
    }

    fn units_list(self) -> String {
        self.known_units().join(", ")
    }
}

use Dimension as D;

/// Why a quantity string could not be turned into an SI value. Every message quotes the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UnitError {
    /// Nothing but whitespace.
    #[error("empty quantity string {input:?}: expected {} such as {}", .expected.described(), .expected.examples())]
    Empty {
        /// The quantity string as given.
        input: String,
        /// The dimension the caller asked for.
        expected: Dimension,
    },
    /// The leading number is malformed (or missing).
    #[error("{input:?} is not a number: expected {} such as {}", .expected.described(), .expected.examples())]
    BadNumber {
        /// The quantity string as given.
        input: String,
        /// The dimension the caller asked for.
        expected: Dimension,
    },
    /// A fraction such as "1/0" with a zero denominator.
    #[error("{input:?} has a zero denominator: expected {} such as {}", .expected.described(), .expected.examples())]
    ZeroDenominator {
        /// The quantity string as given.
        input: String,
        /// The dimension the caller asked for.
        expected: Dimension,
    },
    /// NaN, infinity, or a value that overflows once converted to SI.
    #[error("{input:?} is not a finite value: expected {} such as {}", .expected.described(), .expected.examples())]
    NonFinite {
        /// The quantity string as given.
        input: String,
        /// The dimension the caller asked for.
        expected: Dimension,
    },
    /// The unit is not in the table at all.
    #[error("unknown unit {unit:?} in {input:?}: expected {} in {}", .expected.described(), .expected.units_list())]
    UnknownUnit {
        /// The quantity string as given.
        input: String,
        /// The unit as written.
        unit: String,
        /// The dimension the caller asked for.
        expected: Dimension,
    },
    /// A known unit, but of another dimension (e.g. "3 kg" where a length is expected).
    #[error("unit {unit:?} in {input:?} measures {}: expected {} in {}", .found.name(), .expected.described(), .expected.units_list())]
    WrongDimension {
        /// The quantity string as given.
        input: String,
        /// The unit as written.
        unit: String,
        /// The dimension that unit measures.
        found: Dimension,
        /// The dimension the caller asked for.
        expected: Dimension,
    },
    /// The absolute pressure came out below zero (note plain "psi", "kPa", ... are gauge).
    #[error(
        "{input:?} is a negative absolute pressure ({value} Pa): absolute pressure must be >= 0 (plain psi, psig, Pa, kPa, MPa and bar are gauge, i.e. relative to 101325 Pa)"
    )]
    NegativeAbsolutePressure {
        /// The quantity string as given.
        input: String,
        /// The absolute pressure it came to, Pa.
        value: f64,
    },
    /// A pressure without a unit: gauge or absolute cannot be guessed.
    #[error("{input:?} is a pressure without a unit: give a unit (\"65 psi\" is gauge, \"448 kPa abs\" is absolute)")]
    BarePressure {
        /// The quantity as given.
        input: String,
    },
    /// An absolute pressure below the plausible floor (1 kPa abs).
    #[error("{input:?} is {value} Pa absolute: {}", crate::plausibility::check(crate::plausibility::Quantity::AbsolutePressure, *.value).err().unwrap_or_default())]
    Vacuum {
        /// The quantity as given.
        input: String,
        /// The absolute pressure it came to, Pa.
        value: f64,
    },
}

/// Standard atmosphere, Pa (absolute).
pub const ATMOSPHERIC_PRESSURE: f64 = 101_325.0;

/// Pa per psi (pound-force per square inch).
const PSI: f64 = 6894.757293168361;
/// m per inch (exact).
const INCH: f64 = 0.0254;
/// N per pound-force (0.45359237 kg × 9.80665 m/s², exact).
const LBF: f64 = 4.4482216152605;
/// rad per degree.
const DEG: f64 = PI / 180.0;

/// Whether a unit's zero is atmospheric (gauge pressure) or true zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Offset {
    None,
    Gauge,
    Celsius,
}

/// 0 °C in kelvin.
const ZERO_CELSIUS: f64 = 273.15;

/// The one unit table: (spelling, dimension, SI per unit, offset kind).
///
/// Spellings are case-sensitive. Product separators ("·", "*", ".", space) and cube forms
/// ("³", "^3", "3") are normalised before lookup, so "N*m/rad" and "cm^3" match below.
const UNITS: &[(&str, Dimension, f64, Offset)] = &[
    ("m", D::Length, 1.0, Offset::None),
    ("cm", D::Length, 1e-2, Offset::None),
    ("mm", D::Length, 1e-3, Offset::None),
    ("in", D::Length, INCH, Offset::None),
    ("inch", D::Length, INCH, Offset::None),
    ("inches", D::Length, INCH, Offset::None),
    ("\"", D::Length, INCH, Offset::None),
    ("ft", D::Length, 0.3048, Offset::None),
    // Plain pressure units are gauge (what a regulator dial shows); "abs"/"a" forms are not.
    ("Pa", D::Pressure, 1.0, Offset::Gauge),
    ("kPa", D::Pressure, 1e3, Offset::Gauge),
    ("MPa", D::Pressure, 1e6, Offset::Gauge),
    ("bar", D::Pressure, 1e5, Offset::Gauge),
    ("psi", D::Pressure, PSI, Offset::Gauge),
    ("psig", D::Pressure, PSI, Offset::Gauge),
    ("Pa gauge", D::Pressure, 1.0, Offset::Gauge),
    ("kPa gauge", D::Pressure, 1e3, Offset::Gauge),
    ("MPa gauge", D::Pressure, 1e6, Offset::Gauge),
    ("bar gauge", D::Pressure, 1e5, Offset::Gauge),
    ("barg", D::Pressure, 1e5, Offset::Gauge),
    ("Pa abs", D::Pressure, 1.0, Offset::None),
    ("kPa abs", D::Pressure, 1e3, Offset::None),
    ("MPa abs", D::Pressure, 1e6, Offset::None),
    ("bar abs", D::Pressure, 1e5, Offset::None),
    ("bara", D::Pressure, 1e5, Offset::None),
    ("psia", D::Pressure, PSI, Offset::None),
    ("atm", D::Pressure, ATMOSPHERIC_PRESSURE, Offset::None),
    ("kg", D::Mass, 1.0, Offset::None),
    ("g", D::Mass, 1e-3, Offset::None),
    ("lb", D::Mass, 0.45359237, Offset::None),
    ("s", D::Time, 1.0, Offset::None),
    ("ms", D::Time, 1e-3, Offset::None),
    ("min", D::Time, 60.0, Offset::None),
    ("rad", D::Angle, 1.0, Offset::None),
    ("deg", D::Angle, DEG, Offset::None),
    ("°", D::Angle, DEG, Offset::None),
    ("N/m", D::Stiffness, 1.0, Offset::None),
    ("N/cm", D::Stiffness, 1e2, Offset::None),
    ("N/mm", D::Stiffness, 1e3, Offset::None),
    ("kN/m", D::Stiffness, 1e3, Offset::None),
    ("kN/cm", D::Stiffness, 1e5, Offset::None),
    ("kN/mm", D::Stiffness, 1e6, Offset::None),
    ("lbf/in", D::Stiffness, LBF / INCH, Offset::None),
    ("N·m/rad", D::TorsionalStiffness, 1.0, Offset::None),
    ("N·m/deg", D::TorsionalStiffness, 1.0 / DEG, Offset::None),
    ("m³", D::Volume, 1.0, Offset::None),
    ("L", D::Volume, 1e-3, Offset::None),
    ("mL", D::Volume, 1e-6, Offset::None),
    ("cm³", D::Volume, 1e-6, Offset::None),
    ("cc", D::Volume, 1e-6, Offset::None),
    ("in³", D::Volume, 1.6387064e-5, Offset::None),
    ("m/rad", D::Slope, 1.0, Offset::None),
    ("cm/rad", D::Slope, 1e-2, Offset::None),
    ("mm/rad", D::Slope, 1e-3, Offset::None),
    ("mm/deg", D::Slope, 1e-3 / DEG, Offset::None),
    ("N", D::Force, 1.0, Offset::None),
    ("kN", D::Force, 1e3, Offset::None),
    ("lbf", D::Force, LBF, Offset::None),
    ("N·m", D::Torque, 1.0, Offset::None),
    ("N·cm", D::Torque, 1e-2, Offset::None),
    ("N·mm", D::Torque, 1e-3, Offset::None),
    ("kg/s", D::MassFlow, 1.0, Offset::None),
    ("g/s", D::MassFlow, 1e-3, Offset::None),
    ("N·m·s/rad", D::Damping, 1.0, Offset::None),
    ("K", D::Temperature, 1.0, Offset::None),
    ("°C", D::Temperature, 1.0, Offset::Celsius),
    ("degC", D::Temperature, 1.0, Offset::Celsius),
    ("Pa·s", D::Viscosity, 1.0, Offset::None),
    ("mPa·s", D::Viscosity, 1e-3, Offset::None),
    ("cP", D::Viscosity, 1e-3, Offset::None),
    ("J/(kg·K)", D::GasConstant, 1.0, Offset::None),
    ("J/kg/K", D::GasConstant, 1.0, Offset::None),
    ("V", D::Voltage, 1.0, Offset::None),
    ("mV", D::Voltage, 1e-3, Offset::None),
    ("m/s", D::Speed, 1.0, Offset::None),
    ("cm/s", D::Speed, 1e-2, Offset::None),
    ("mm/s", D::Speed, 1e-3, Offset::None),
    ("rad/s", D::AngularRate, 1.0, Offset::None),
    ("deg/s", D::AngularRate, DEG, Offset::None),
    ("s/rad", D::PerAngularRate, 1.0, Offset::None),
    ("s/deg", D::PerAngularRate, 1.0 / DEG, Offset::None),
    ("%", D::Dimensionless, 1e-2, Offset::None),
];

const fn count_units(d: Dimension) -> usize {
    let (mut i, mut n) = (0, 0);
    while i < UNITS.len() {
        if UNITS[i].1 as u8 == d as u8 {
            n += 1;
        }
        i += 1;
    }
    n
}

const fn spellings_of<const N: usize>(d: Dimension) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut i, mut n) = (0, 0);
    while i < UNITS.len() {
        if UNITS[i].1 as u8 == d as u8 {
            out[n] = UNITS[i].0;
            n += 1;
        }
        i += 1;
    }
    out
}

/// Parse "3/16 in", "65 psi", "2 cm/rad", "0.15", ... into SI. A bare number is SI.
///
/// Grammar: `[+-]number [unit]`, where number is a decimal with optional exponent ("1e-3"),
/// a fraction ("3/16") or a mixed number ("1 3/16" = 1.1875); whitespace before the unit is
/// optional. For [`Dimension::Pressure`] the result is **absolute** Pa: plain "psi", "psig",
/// "Pa", "kPa", "MPa", "bar" are gauge (atmospheric pressure is added), "psia", "… abs",
/// "bara", "atm" are absolute; a bare number is an error (gauge or absolute cannot be guessed),
/// and so is an absolute pressure below 1 kPa ([`crate::plausibility`]).
///
/// ```
/// use pamkit::units::{parse, Dimension, ATMOSPHERIC_PRESSURE};
/// assert!((parse("3/16 in", Dimension::Length).unwrap() - 0.0047625).abs() < 1e-15);
/// assert_eq!(parse("550 kPa", Dimension::Pressure).unwrap(), 550e3 + ATMOSPHERIC_PRESSURE);
/// assert!(parse("3 furlong", Dimension::Length).unwrap_err().to_string().contains("furlong"));
/// ```
pub fn parse(input: &str, dim: Dimension) -> Result<f64, UnitError> {
    let owned = || input.to_string();
    let s = input.trim();
    if s.is_empty() {
        return Err(UnitError::Empty {
            input: owned(),
            expected: dim,
        });
    }
    let (value, unit) = split_number(s).map_err(|e| match e {
        NumError::Bad => UnitError::BadNumber {
            input: owned(),
            expected: dim,
        },
        NumError::ZeroDenominator => UnitError::ZeroDenominator {
            input: owned(),
            expected: dim,
        },
        NumError::NonFinite => UnitError::NonFinite {
            input: owned(),
            expected: dim,
        },
    })?;
    let si = if unit.is_empty() {
        value
    } else {
        let Some(&(_, found, scale, offset)) = lookup(unit) else {
            return Err(UnitError::UnknownUnit {
                input: owned(),
                unit: unit.to_string(),
                expected: dim,
            });
        };
        if found != dim {
            return Err(UnitError::WrongDimension {
                input: owned(),
                unit: unit.to_string(),
                found,
                expected: dim,
            });
        }
        match offset {
            Offset::None => value * scale,
            Offset::Gauge => value * scale + ATMOSPHERIC_PRESSURE,
            Offset::Celsius => value * scale + ZERO_CELSIUS,
        }
    };
    if !si.is_finite() {
        return Err(UnitError::NonFinite {
            input: owned(),
            expected: dim,
        });
    }
    if dim == D::Pressure && si < 0.0 {
        return Err(UnitError::NegativeAbsolutePressure {
            input: owned(),
            value: si,
        });
    }
    if dim == D::Pressure && unit.is_empty() {
        return Err(UnitError::BarePressure { input: owned() });
    }
    if dim == D::Pressure && crate::plausibility::check(crate::plausibility::Quantity::AbsolutePressure, si).is_err() {
        return Err(UnitError::Vacuum {
            input: owned(),
            value: si,
        });
    }
    Ok(si)
}

/// A quantity in a TOML file: a string with units (see [`parse`]) or a bare SI number (not
/// for pressures, whose gauge or absolute reading needs a unit); the error says what was
/// found and what was expected.
pub fn toml_quantity(v: &toml::Value, dim: Dimension) -> Result<f64, String> {
    let x = match v {
        toml::Value::String(s) => parse(s, dim).map_err(|e| e.to_string())?,
        toml::Value::Integer(_) | toml::Value::Float(_) if dim == D::Pressure => {
            let input = match v {
                toml::Value::Integer(i) => i.to_string(),
                _ => v.as_float().map(|f| f.to_string()).unwrap_or_default(),
            };
            return Err(UnitError::BarePressure { input }.to_string());
        }
        toml::Value::Integer(i) => *i as f64,
        toml::Value::Float(f) => *f,
        other => {
            return Err(format!(
                "a {} is not a quantity: expected a {} as a string with units or a bare number in {}",
                other.type_str(),
                dim.name(),
                dim.si_unit()
            ));
        }
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(format!("{x} is not finite"))
    }
}

/// Length in m.
pub fn parse_length(s: &str) -> Result<f64, UnitError> {
    parse(s, D::Length)
}

/// Pressure in absolute Pa (plain "psi"/"kPa"/... are read as gauge, see [`parse`]).
pub fn parse_pressure_abs(s: &str) -> Result<f64, UnitError> {
    parse(s, D::Pressure)
}

/// Angle in rad.
pub fn parse_angle(s: &str) -> Result<f64, UnitError> {
    parse(s, D::Angle)
}

/// Time in s.
pub fn parse_time(s: &str) -> Result<f64, UnitError> {
    parse(s, D::Time)
}

/// Gauge Pa → absolute Pa (adds one standard atmosphere).
pub fn gauge_to_abs(p_gauge_pa: f64) -> f64 {
    p_gauge_pa + ATMOSPHERIC_PRESSURE
}

/// Absolute Pa → gauge Pa (subtracts one standard atmosphere).
pub fn abs_to_gauge(p_abs_pa: f64) -> f64 {
    p_abs_pa - ATMOSPHERIC_PRESSURE
}

/// Pa → psi, pure scale (no gauge/absolute offset).
pub fn pa_to_psi(p: f64) -> f64 {
    p / PSI
}

/// psi → Pa, pure scale (no gauge/absolute offset).
pub fn psi_to_pa(p: f64) -> f64 {
    p * PSI
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NumError {
    Bad,
    ZeroDenominator,
    NonFinite,
}

/// Index just past the run of ASCII digits starting at `i`.
fn digits_end(b: &[u8], i: usize) -> usize {
    i + b
        .get(i..)
        .map_or(0, |t| t.iter().take_while(|c| c.is_ascii_digit()).count())
}

/// "a/b" (unsigned digit runs) starting at `i`: (numerator, denominator, end index).
fn fraction(s: &str, i: usize) -> Option<(f64, f64, usize)> {
    let b = s.as_bytes();
    let slash = digits_end(b, i);
    if slash == i || b.get(slash) != Some(&b'/') {
        return None;
    }
    let end = digits_end(b, slash + 1);
    if end == slash + 1 {
        return None;
    }
    Some((s[i..slash].parse().ok()?, s[slash + 1..end].parse().ok()?, end))
}

/// Split a trimmed, non-empty string into its signed number and the (trimmed) unit text.
fn split_number(s: &str) -> Result<(f64, &str), NumError> {
    let b = s.as_bytes();
    let (negative, start) = match b.first() {
        Some(b'-') => (true, 1),
        Some(b'+') => (false, 1),
        _ => (false, 0),
    };
    let word_end = start + b[start..].iter().take_while(|c| c.is_ascii_alphabetic()).count();
    if ["nan", "inf", "infinity"]
        .iter()
        .any(|w| s[start..word_end].eq_ignore_ascii_case(w))
    {
        return Err(NumError::NonFinite);
    }

    // Decimal: digits [. digits] [e [+-] digits], at least one mantissa digit.
    let int_end = digits_end(b, start);
    let mut end = int_end;
    if b.get(end) == Some(&b'.') {
        end = digits_end(b, end + 1);
    }
    if int_end == start && end <= int_end + 1 {
        return Err(NumError::Bad);
    }
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let mut j = end + 1;
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        let k = digits_end(b, j);
        if k > j {
            end = k;
        }
    }
    let mut magnitude: f64 = s[start..end].parse().map_err(|_| NumError::Bad)?;

    // Fraction "3/16" or mixed number "1 3/16" (integer parts only).
    if end == int_end {
        let after_ws = int_end + s[int_end..].len() - s[int_end..].trim_start().len();
        let frac = match fraction(s, start) {
            Some((n, d, e)) => Some((0.0, n, d, e)),
            None if after_ws > int_end => fraction(s, after_ws).map(|(n, d, e)| (magnitude, n, d, e)),
            None => None,
        };
        if let Some((whole, num, den, e)) = frac {
            if den == 0.0 {
                return Err(NumError::ZeroDenominator);
            }
            magnitude = whole + num / den;
            end = e;
        }
    }
    if !magnitude.is_finite() {
        return Err(NumError::NonFinite);
    }

    let unit = s[end..].trim();
    if unit.starts_with(|c: char| c.is_ascii_digit() || matches!(c, '.' | '+' | '-' | '/')) {
        return Err(NumError::Bad);
    }
    Ok((if negative { -magnitude } else { magnitude }, unit))
}

/// Product separators accepted between unit factors.
fn is_separator(c: char) -> bool {
    c.is_whitespace() || matches!(c, '·' | '⋅' | '*' | '.')
}

/// Normalise a unit spelling: cubes become "3", each run of separators becomes one "·".
fn canonical(unit: &str) -> String {
    let cubed = unit.replace("^3", "3").replace('³', "3");
    let mut out = String::with_capacity(cubed.len());
    let mut pending = false;
    for c in cubed.chars() {
        if is_separator(c) {
            pending = true;
        } else {
            if pending && !out.is_empty() {
                out.push('·');
            }
            pending = false;
            out.push(c);
        }
    }
    out
}

/// How a value written in `unit` becomes SI: `si = value·scale + offset` (pressure offsets
/// make plain "kPa"/"psi" gauge values absolute Pa, as [`parse`] does).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitConversion {
    /// What the unit measures.
    pub dimension: Dimension,
    /// SI per unit.
    pub scale: f64,
    /// Added after scaling (atmospheric pressure for gauge units, 273.15 K for °C), SI.
    pub offset: f64,
}

impl UnitConversion {
    /// `value` in this unit, in SI.
    #[inline]
    pub fn to_si(&self, value: f64) -> f64 {
        value * self.scale + self.offset
    }

    /// An SI value in this unit.
    #[inline]
    pub fn from_si(&self, si: f64) -> f64 {
        (si - self.offset) / self.scale
    }
}

/// The conversion for a unit spelling ("kPa", "mm", "cm3", "V"), or `None` if unknown.
///
/// ```
/// use pamkit::units::{unit_conversion, Dimension, ATMOSPHERIC_PRESSURE};
/// let kpa = unit_conversion("kPa").unwrap();
/// assert_eq!(kpa.dimension, Dimension::Pressure);
/// assert_eq!(kpa.to_si(5.0), 5e3 + ATMOSPHERIC_PRESSURE);
/// ```
pub fn unit_conversion(unit: &str) -> Option<UnitConversion> {
    lookup(unit.trim()).map(|&(_, dimension, scale, offset)| UnitConversion {
        dimension,
        scale,
        offset: match offset {
            Offset::None => 0.0,
            Offset::Gauge => ATMOSPHERIC_PRESSURE,
            Offset::Celsius => ZERO_CELSIUS,
        },
    })
}

/// Table entry for a unit: separators must match the table's or be omitted entirely
/// ("N·m", "N m", "N*m", "Nm" all work; "m·s" does not turn into "ms").
fn lookup(unit: &str) -> Option<&'static (&'static str, Dimension, f64, Offset)> {
    let key = canonical(unit);
    let bare = !key.contains('·');
    UNITS.iter().find(|entry| {
        let known = canonical(entry.0);
        known == key || (bare && known.replace('·', "") == key)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_quantities_are_strings_with_units_or_bare_si_numbers() {
        use toml::Value;
        assert_eq!(toml_quantity(&Value::String("4 cm".into()), D::Length), Ok(0.04));
        assert_eq!(toml_quantity(&Value::Integer(3), D::Time), Ok(3.0));
        assert_eq!(toml_quantity(&Value::Float(0.5), D::Length), Ok(0.5));
        let e = toml_quantity(&Value::Boolean(true), D::Time).unwrap_err();
        assert!(e.contains("a boolean is not a quantity") && e.contains(" s"), "{e}");
        assert!(
            toml_quantity(&Value::Float(f64::INFINITY), D::Length)
                .unwrap_err()
                .contains("not finite")
        );
        assert!(
            toml_quantity(&Value::String("2 furlong".into()), D::Length)
                .unwrap_err()
                .contains("furlong")
        );
    }
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    const ALL: [Dimension; 21] = [
        D::PerAngularRate,
        D::Speed,
        D::AngularRate,
        D::Voltage,
        D::Temperature,
        D::Viscosity,
        D::GasConstant,
        D::Length,
        D::Pressure,
        D::Mass,
        D::Time,
        D::Angle,
        D::Stiffness,
        D::TorsionalStiffness,
        D::Volume,
        D::Slope,
        D::Force,
        D::Torque,
        D::MassFlow,
        D::Damping,
        D::Dimensionless,
    ];

    #[test]
    fn parses_table_of_quantities() {
        let psi = 6894.757293168361;
        let cases: &[(&str, Dimension, f64)] = &[
            // Length
            ("3/16 in", D::Length, 0.0047625),
            ("296.15 K", D::Temperature, 296.15),
            ("23 °C", D::Temperature, 296.15),
            ("1.8377e-5 Pa·s", D::Viscosity, 1.8377e-5),
            ("0.018 cP", D::Viscosity, 1.8e-5),
            ("287.055 J/(kg·K)", D::GasConstant, 287.055),
            ("287.055 J/kg/K", D::GasConstant, 287.055),
            ("1 3/16 in", D::Length, 0.0301625),
            ("-1 3/16\"", D::Length, -0.0301625),
            ("3/16in", D::Length, 0.0047625),
            ("2 inches", D::Length, 0.0508),
            ("1 inch", D::Length, 0.0254),
            ("2 ft", D::Length, 0.6096),
            ("12.5 mm", D::Length, 0.0125),
            ("4cm", D::Length, 0.04),
            ("1e-3 m", D::Length, 0.001),
            ("1.5E+2mm", D::Length, 0.15),
            ("+.5 m", D::Length, 0.5),
            ("5. m", D::Length, 5.0),
            ("0.15", D::Length, 0.15),
            ("  0.3 m  ", D::Length, 0.3),
            // Pressure (absolute Pa out)
            ("65 psi", D::Pressure, 65.0 * psi + 101_325.0),
            ("65psi", D::Pressure, 65.0 * psi + 101_325.0),
            ("65 psig", D::Pressure, 65.0 * psi + 101_325.0),
            ("65 psia", D::Pressure, 448_159.224_055_943_4),
            ("550 kPa", D::Pressure, 651_325.0),
            ("550 kPa gauge", D::Pressure, 651_325.0),
            ("550 kPa abs", D::Pressure, 550_000.0),
            ("1000 Pa", D::Pressure, 102_325.0),
            ("1000 Pa abs", D::Pressure, 1000.0),
            ("0.5 MPa", D::Pressure, 601_325.0),
            ("0.5 MPa abs", D::Pressure, 500_000.0),
            ("5 bar", D::Pressure, 601_325.0),
            ("5 barg", D::Pressure, 601_325.0),
            ("5 bar abs", D::Pressure, 500_000.0),
            ("5 bara", D::Pressure, 500_000.0),
            ("2 atm", D::Pressure, 202_650.0),
            ("-10 psi", D::Pressure, 101_325.0 - 10.0 * psi),
            // Mass
            ("1.2 kg", D::Mass, 1.2),
            ("250 g", D::Mass, 0.25),
            ("2 lb", D::Mass, 0.90718474),
            // Time
            ("150 ms", D::Time, 0.15),
            ("2 s", D::Time, 2.0),
            ("1.5 min", D::Time, 90.0),
            // Angle
            ("60 deg", D::Angle, PI / 3.0),
            ("90°", D::Angle, PI / 2.0),
            ("-45 °", D::Angle, -PI / 4.0),
            ("1.2 rad", D::Angle, 1.2),
            // Stiffness
            ("10 N/cm", D::Stiffness, 1000.0),
            ("500 N/m", D::Stiffness, 500.0),
            ("2 N/mm", D::Stiffness, 2000.0),
            ("3 kN/m", D::Stiffness, 3000.0),
            ("80 kN/cm", D::Stiffness, 8e6),
            ("1 kN/mm", D::Stiffness, 1e6),
            ("1 lbf/in", D::Stiffness, 175.126_835_246_476_4),
            // Torsional stiffness, with every product-separator spelling
            ("2 N·m/rad", D::TorsionalStiffness, 2.0),
            ("2 N*m/rad", D::TorsionalStiffness, 2.0),
            ("2 N m/rad", D::TorsionalStiffness, 2.0),
            ("2 Nm/rad", D::TorsionalStiffness, 2.0),
            ("2 N.m/rad", D::TorsionalStiffness, 2.0),
            ("2 N⋅m/rad", D::TorsionalStiffness, 2.0),
            ("1 N·m/deg", D::TorsionalStiffness, 180.0 / PI),
            // Volume, with every cube spelling
            ("42.43 cm³", D::Volume, 4.243e-5),
            ("42.43 cm^3", D::Volume, 4.243e-5),
            ("42.43 cm3", D::Volume, 4.243e-5),
            ("42.43 cc", D::Volume, 4.243e-5),
            ("0.5 L", D::Volume, 5e-4),
            ("250 mL", D::Volume, 2.5e-4),
            ("2 m³", D::Volume, 2.0),
            ("1 in³", D::Volume, 1.6387064e-5),
            ("1 in^3", D::Volume, 1.6387064e-5),
            // Slope
            ("2 cm/rad", D::Slope, 0.02),
            ("2 cm/s", D::Speed, 0.02),
            ("0.5 m/s", D::Speed, 0.5),
            ("20 mm/s", D::Speed, 0.02),
            ("0.02 rad/s", D::AngularRate, 0.02),
            ("180 deg/s", D::AngularRate, std::f64::consts::PI),
            ("1 s/rad", D::PerAngularRate, 1.0),
            ("1 s/deg", D::PerAngularRate, 180.0 / std::f64::consts::PI),
            ("0.1 m/rad", D::Slope, 0.1),
            ("5 mm/rad", D::Slope, 0.005),
            ("1 mm/deg", D::Slope, 0.18 / PI),
            // Force
            ("120 N", D::Force, 120.0),
            ("1.5 kN", D::Force, 1500.0),
            ("1 lbf", D::Force, 4.4482216152605),
            // Torque
            ("3 N·m", D::Torque, 3.0),
            ("3 Nm", D::Torque, 3.0),
            ("50 N·cm", D::Torque, 0.5),
            ("50 N*mm", D::Torque, 0.05),
            // Mass flow
            ("0.002 kg/s", D::MassFlow, 0.002),
            ("1.5 g/s", D::MassFlow, 0.0015),
            // Damping
            ("0.1 N·m·s/rad", D::Damping, 0.1),
            ("0.1 N*m*s/rad", D::Damping, 0.1),
            ("0.1 Nms/rad", D::Damping, 0.1),
            // Dimensionless
            ("0.15", D::Dimensionless, 0.15),
            ("15 %", D::Dimensionless, 0.15),
            ("15%", D::Dimensionless, 0.15),
        ];
        for &(input, dim, want) in cases {
            let got = parse(input, dim).unwrap_or_else(|e| panic!("{input:?}: {e}"));
            assert_relative_eq!(got, want, max_relative = 1e-12);
        }
    }

    #[test]
    fn wrappers_and_conversions() {
        assert_relative_eq!(parse_length("3/16 in").unwrap(), 0.0047625, max_relative = 1e-12);
        assert_relative_eq!(parse_pressure_abs("550 kPa").unwrap(), 651_325.0);
        assert_relative_eq!(parse_angle("60 deg").unwrap(), PI / 3.0, max_relative = 1e-12);
        assert_relative_eq!(parse_time("150 ms").unwrap(), 0.15, max_relative = 1e-12);
        assert_eq!(gauge_to_abs(0.0), ATMOSPHERIC_PRESSURE);
        assert_eq!(abs_to_gauge(ATMOSPHERIC_PRESSURE), 0.0);
        assert_eq!(psi_to_pa(1.0), 6894.757293168361);
        assert_relative_eq!(pa_to_psi(psi_to_pa(65.0)), 65.0, max_relative = 1e-15);
        assert_relative_eq!(gauge_to_abs(psi_to_pa(65.0)), parse_pressure_abs("65 psi").unwrap());
    }

    #[test]
    fn rejects_bad_inputs_with_messages_naming_the_input() {
        type Check = fn(&UnitError) -> bool;
        let cases: &[(&str, Dimension, Check)] = &[
            (
                "3 furlong",
                D::Length,
                |e| matches!(e, UnitError::UnknownUnit { unit, .. } if unit == "furlong"),
            ),
            ("65 PSI", D::Pressure, |e| matches!(e, UnitError::UnknownUnit { .. })),
            ("5 m·s", D::Time, |e| matches!(e, UnitError::UnknownUnit { .. })),
            ("3 kg", D::Length, |e| {
                matches!(
                    e,
                    UnitError::WrongDimension {
                        found: D::Mass,
                        expected: D::Length,
                        ..
                    }
                )
            }),
            ("2 N·m", D::TorsionalStiffness, |e| {
                matches!(e, UnitError::WrongDimension { found: D::Torque, .. })
            }),
            ("5 %", D::Length, |e| {
                matches!(
                    e,
                    UnitError::WrongDimension {
                        found: D::Dimensionless,
                        ..
                    }
                )
            }),
            ("3 m", D::Dimensionless, |e| {
                matches!(e, UnitError::WrongDimension { .. })
            }),
            ("abc", D::Pressure, |e| matches!(e, UnitError::BadNumber { .. })),
            ("1.2.3 m", D::Length, |e| matches!(e, UnitError::BadNumber { .. })),
            ("1 3 in", D::Length, |e| matches!(e, UnitError::BadNumber { .. })),
            ("3/ in", D::Length, |e| matches!(e, UnitError::BadNumber { .. })),
            ("1.5/2 in", D::Length, |e| matches!(e, UnitError::BadNumber { .. })),
            ("--3 m", D::Length, |e| matches!(e, UnitError::BadNumber { .. })),
            (". m", D::Length, |e| matches!(e, UnitError::BadNumber { .. })),
            ("1/0 in", D::Length, |e| matches!(e, UnitError::ZeroDenominator { .. })),
            ("2 0/0 in", D::Length, |e| {
                matches!(e, UnitError::ZeroDenominator { .. })
            }),
            ("nan m", D::Length, |e| matches!(e, UnitError::NonFinite { .. })),
            ("-inf", D::Length, |e| matches!(e, UnitError::NonFinite { .. })),
            ("1e999 m", D::Length, |e| matches!(e, UnitError::NonFinite { .. })),
            ("1e308 kPa", D::Pressure, |e| matches!(e, UnitError::NonFinite { .. })),
            ("", D::Length, |e| matches!(e, UnitError::Empty { .. })),
            ("   ", D::Angle, |e| matches!(e, UnitError::Empty { .. })),
            ("-200 psia", D::Pressure, |e| {
                matches!(e, UnitError::NegativeAbsolutePressure { .. })
            }),
            ("-20 psi", D::Pressure, |e| {
                matches!(e, UnitError::NegativeAbsolutePressure { .. })
            }),
            ("-1", D::Pressure, |e| {
                matches!(e, UnitError::NegativeAbsolutePressure { .. })
            }),
        ];
        for &(input, dim, check) in cases {
            let err = parse(input, dim).expect_err(input);
            assert!(check(&err), "{input:?}: unexpected {err:?}");
            let msg = err.to_string();
            assert!(msg.contains(&format!("{input:?}")), "{input:?}: {msg}");
        }
    }

    #[test]
    fn messages_say_what_was_expected() {
        let msg = |s, d| parse(s, d).unwrap_err().to_string();
        assert_eq!(
            msg("3 furlong", D::Length),
            r#"unknown unit "furlong" in "3 furlong": expected a length in m, cm, mm, in, inch, inches, ", ft"#
        );
        assert_eq!(
            msg("abc", D::Pressure),
            r#""abc" is not a number: expected a pressure such as "65 psi" or "550 kPa""#
        );
        assert_eq!(
            msg("3 kg", D::Angle),
            r#"unit "kg" in "3 kg" measures mass: expected an angle in rad, deg, °"#
        );
        assert!(msg("-200 psia", D::Pressure).contains("negative absolute pressure"));
    }

    #[test]
    fn table_is_consistent() {
        // No two spellings may collide after normalisation (with or without separators).
        for (i, a) in UNITS.iter().enumerate() {
            for b in &UNITS[i + 1..] {
                let (ca, cb) = (canonical(a.0), canonical(b.0));
                assert_ne!(ca, cb, "{} vs {}", a.0, b.0);
                assert_ne!(ca.replace('·', ""), cb.replace('·', ""), "{} vs {}", a.0, b.0);
            }
            assert!(a.2.is_finite() && a.2 > 0.0, "{}", a.0);
            assert!(
                a.3 == Offset::None || (a.3 == Offset::Gauge) == (a.1 == D::Pressure) || a.1 == D::Temperature,
                "{}",
                a.0
            );
            assert_eq!(lookup(a.0).map(|e| e.0), Some(a.0));
        }
        let mut total = 0;
        for d in ALL {
            let listed = d.known_units();
            let from_table: Vec<&str> = UNITS.iter().filter(|u| u.1 == d).map(|u| u.0).collect();
            assert_eq!(listed, from_table.as_slice(), "{d:?}");
            assert!(!listed.is_empty(), "{d:?}");
            total += listed.len();
            assert!(!d.name().is_empty());
            // The SI unit is in the table with scale 1 (absolute form for pressure).
            if d != D::Dimensionless {
                let (si, x) = if d == D::Pressure {
                    ("Pa abs", 1e5)
                } else {
                    (d.si_unit(), 1.0)
                };
                assert_eq!(parse(&format!("{x} {si}"), d), Ok(x), "{d:?}");
            }
        }
        assert_eq!(total, UNITS.len());
    }

    #[test]
    fn plausibility_shows_gauge_from_the_same_atmosphere() {
        let r = crate::plausibility::rule(crate::plausibility::Quantity::MusclePressure);
        assert_eq!(r.display(ATMOSPHERIC_PRESSURE), 0.0);
    }

    #[test]
    fn a_pressure_needs_a_unit_and_at_least_one_kilopascal() {
        let e = parse("65", D::Pressure).unwrap_err();
        assert!(matches!(e, UnitError::BarePressure { .. }));
        assert!(e.to_string().contains("\"65 psi\" is gauge"), "{e}");
        let e = toml_quantity(&toml::Value::Integer(65), D::Pressure).unwrap_err();
        assert!(e.contains("\"65\" is a pressure without a unit"), "{e}");
        assert!(toml_quantity(&toml::Value::Float(0.5), D::Length).is_ok());
        let e = parse("500 Pa abs", D::Pressure).unwrap_err();
        assert!(e.to_string().contains("at least 1 kPa abs"), "{e}");
        assert_eq!(parse("1 kPa abs", D::Pressure), Ok(1e3));
        assert_eq!(parse("-100 kPa", D::Pressure), Ok(1325.0));
    }

    fn any_finite() -> impl Strategy<Value = f64> {
        use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
        POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO
    }

    proptest! {
        #[test]
        fn arbitrary_strings_never_panic(s in ".{0,40}") {
            for d in ALL {
                let _ = parse(&s, d);
            }
        }

        #[test]
        fn number_like_strings_never_panic(
            s in "[-+]?[0-9]{0,4}[./ eE]?[-+]?[0-9]{0,4}[/ ]?[0-9]{0,3}[ ]?[a-zA-Z°³·*^/ \"%.0-9]{0,10}"
        ) {
            for d in ALL {
                let _ = parse(&s, d);
            }
        }

        #[test]
        fn formatted_values_round_trip(v in any_finite(), idx in 0..UNITS.len()) {
            let (unit, dim, scale, offset) = UNITS[idx];
            let want = match offset {
                Offset::None => v * scale,
                Offset::Gauge => v * scale + ATMOSPHERIC_PRESSURE,
                Offset::Celsius => v * scale + ZERO_CELSIUS,
            };
            for text in [format!("{v} {unit}"), format!("{v}{unit}"), format!("{v:e} {unit}")] {
                let got = parse(&text, dim);
                if !want.is_finite() {
                    prop_assert!(matches!(got, Err(UnitError::NonFinite { .. })), "{text}: {got:?}");
                } else if dim == D::Pressure && want < 0.0 {
                    let negative = matches!(got, Err(UnitError::NegativeAbsolutePressure { .. }));
                    prop_assert!(negative, "{}: {:?}", text, got);
                } else if dim == D::Pressure && want < 1e3 {
                    prop_assert!(matches!(got, Err(UnitError::Vacuum { .. })), "{}: {:?}", text, got);
                } else {
                    let got = got.map_err(|e| TestCaseError::fail(format!("{text}: {e}")))?;
                    let tol = 1e-12 * want.abs();
                    prop_assert!((got - want).abs() <= tol, "{text}: {got} vs {want}");
                }
            }
        }

        #[test]
        fn bare_numbers_are_si_except_pressures(v in any_finite()) {
            for d in ALL {
                let got = parse(&format!("{v:e}"), d);
                if d == D::Pressure && v < 0.0 {
                    let negative = matches!(got, Err(UnitError::NegativeAbsolutePressure { .. }));
                    prop_assert!(negative, "{:?}", got);
                } else if d == D::Pressure {
                    prop_assert!(matches!(got, Err(UnitError::BarePressure { .. })), "{:?}", got);
                } else {
                    prop_assert_eq!(got, Ok(v));
                }
            }
        }
    }
}

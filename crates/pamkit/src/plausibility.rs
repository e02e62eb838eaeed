//! Physical plausibility of input values, checked once at the file boundary: a number that
//! parses but cannot describe a PAM robot (a 1e308 L tank, 65 Pa absolute, a 5 m muscle
//! contraction) is refused with the range it should be in, rather than simulated into a
//! plausible-looking wrong answer.
//!
//! [`RULES`] is the one table of ranges; the README prints it (a test keeps the two equal).

/// A kind of input quantity with a plausible range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Any absolute pressure (tank, source, muscle start).
    AbsolutePressure,
    /// A tank or source pressure.
    SourcePressure,
    /// A muscle pressure in calibration data (checked absolute, shown gauge).
    MusclePressure,
    /// A source tank's volume.
    TankVolume,
    /// A muscle's dead volume (fittings, tube).
    DeadVolume,
    /// A length of a part: muscle, tube, pulley radius, cam, lever.
    PartLength,
    /// A tube's inner diameter.
    TubeDiameter,
    /// A tube's wall roughness.
    Roughness,
    /// A rigid link's mass.
    LinkMass,
    /// A tendon's (linear) stiffness.
    TendonStiffness,
    /// An antagonistic spring's torsional stiffness.
    SpringStiffness,
    /// A joint's viscous damping.
    Damping,
    /// A muscle contraction in calibration data.
    Contraction,
    /// A muscle force in calibration data.
    MuscleForce,
}

/// One plausibility rule: values of `quantity` outside `[low, high]` (SI) are errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    /// What the rule covers.
    pub quantity: Quantity,
    /// Its name in messages and the README table.
    pub name: &'static str,
    /// Lowest plausible value, SI.
    pub low: f64,
    /// Highest plausible value, SI.
    pub high: f64,
    /// Unit the range is shown in.
    pub unit: &'static str,
    /// SI value of one `unit`.
    pub scale: f64,
    /// Offset added to SI before scaling for display (−1 atm to show gauge), SI.
    pub offset: f64,
    /// Why the range is what it is.
    pub why: &'static str,
}

/// Standard atmosphere, Pa (as `units::ATMOSPHERIC_PRESSURE`, which sits above this module;
/// a test in `units` checks they agree).
const ATM: f64 = 101_325.0;

/// The plausible ranges, in the order the README lists them.
pub static RULES: &[Rule] = &[
    Rule {
        quantity: Quantity::AbsolutePressure,
        name: "absolute pressure",
        low: 1e3,
        high: f64::INFINITY,
        unit: "kPa abs",
        scale: 1e3,
        offset: 0.0,
        why: "below 1 kPa absolute is a hard vacuum: a gauge value without its unit",
    },
    Rule {
        quantity: Quantity::SourcePressure,
        name: "tank or source pressure",
        low: 1e3,
        high: 10e6,
        unit: "kPa abs",
        scale: 1e3,
        offset: 0.0,
        why: "PAMs burst near 1 MPa; 10 MPa is a scuba tank",
    },
    Rule {
        quantity: Quantity::MusclePressure,
        name: "muscle pressure (data)",
        low: 0.0,
        high: ATM + 2e6,
        unit: "kPa gauge",
        scale: 1e3,
        offset: -ATM,
        why: "PAMs are rated below 1 MPa gauge; more is a unit mix-up (kPa read as psi)",
    },
    Rule {
        quantity: Quantity::TankVolume,
        name: "tank volume",
        low: 1e-6,
        high: 1.0,
        unit: "L",
        scale: 1e-3,
        offset: 0.0,
        why: "1 mL to 1000 L covers a muscle's own volume to a workshop receiver",
    },
    Rule {
        quantity: Quantity::DeadVolume,
        name: "dead volume",
        low: 0.0,
        high: 1e-3,
        unit: "L",
        scale: 1e-3,
        offset: 0.0,
        why: "fittings and a tube hold millilitres, not more than a litre",
    },
    Rule {
        quantity: Quantity::PartLength,
        name: "part length",
        low: 1e-4,
        high: 10.0,
        unit: "m",
        scale: 1.0,
        offset: 0.0,
        why: "muscles, tubes, pulleys, cams and levers from 0.1 mm to 10 m",
    },
    Rule {
        quantity: Quantity::TubeDiameter,
        name: "tube inner diameter",
        low: 1e-4,
        high: 0.1,
        unit: "mm",
        scale: 1e-3,
        offset: 0.0,
        why: "pneumatic tubing is 0.1–100 mm bore",
    },
    Rule {
        quantity: Quantity::Roughness,
        name: "tube roughness",
        low: 0.0,
        high: 1e-3,
        unit: "mm",
        scale: 1e-3,
        offset: 0.0,
        why: "drawn tubing is about 1.5 µm; 1 mm is rough cast iron",
    },
    Rule {
        quantity: Quantity::LinkMass,
        name: "link mass",
        low: 1e-3,
        high: 1e3,
        unit: "kg",
        scale: 1.0,
        offset: 0.0,
        why: "1 g to 1 t per link",
    },
    Rule {
        quantity: Quantity::TendonStiffness,
        name: "tendon stiffness",
        low: 1e2,
        high: 1e9,
        unit: "N/m",
        scale: 1.0,
        offset: 0.0,
        why: "a rubber band to a steel rod",
    },
    Rule {
        quantity: Quantity::SpringStiffness,
        name: "spring stiffness",
        low: 0.0,
        high: 1e4,
        unit: "N·m/rad",
        scale: 1.0,
        offset: 0.0,
        why: "the thesis' springs are a few N·m/rad",
    },
    Rule {
        quantity: Quantity::Damping,
        name: "joint damping",
        low: 0.0,
        high: 1e3,
        unit: "N·m·s/rad",
        scale: 1.0,
        offset: 0.0,
        why: "a joint that needs 1 kN·m to turn at 1 rad/s is locked",
    },
    Rule {
        quantity: Quantity::Contraction,
        name: "muscle contraction (data)",
        low: -0.2,
        high: 1.0,
        unit: "m",
        scale: 1.0,
        offset: 0.0,
        why: "a muscle shortens by under 40 % of a length below 2.5 m; more is cm read as m",
    },
    Rule {
        quantity: Quantity::MuscleForce,
        name: "muscle force (data)",
        low: -1e3,
        high: 5e4,
        unit: "kN",
        scale: 1e3,
        offset: 0.0,
        why: "the strongest PAMs pull about 6 kN; more is N read as kN",
    },
];

/// The rule for `quantity`.
pub fn rule(quantity: Quantity) -> &'static Rule {
    RULES.iter().find(|r| r.quantity == quantity).unwrap_or(&RULES[0])
}

impl Rule {
    /// `si` in the rule's display unit.
    pub fn display(&self, si: f64) -> f64 {
        (si + self.offset) / self.scale
    }

    /// The range as text, e.g. `1–1000000 mL`.
    pub fn range_text(&self) -> String {
        let (lo, hi) = (self.display(self.low), self.display(self.high));
        if self.high.is_infinite() {
            format!("at least {} {}", fmt(lo), self.unit)
        } else {
            format!("{} to {} {}", fmt(lo), fmt(hi), self.unit)
        }
    }
}

/// A number in short form: integers plainly, very large or small ones in exponent form,
/// others rounded to 4 decimals.
fn fmt(x: f64) -> String {
    if x == x.round() && x.abs() < 1e12 {
        format!("{x:.0}")
    } else if x.abs() >= 1e12 || x.abs() < 1e-4 {
        format!("{x:.3e}")
    } else {
        format!("{}", (x * 1e4).round() / 1e4)
    }
}

/// Check `si` against the rule for `quantity`: `Err` says the value, the range and why.
pub fn check(quantity: Quantity, si: f64) -> Result<f64, String> {
    let r = rule(quantity);
    if si.is_finite() && si >= r.low && si <= r.high {
        Ok(si)
    } else {
        let shown = match r.display(si) {
            d if d.is_finite() => format!("{} {}", fmt(d), r.unit),
            _ => format!("{si:e} (SI)"),
        };
        Err(format!(
            "{shown} is not a plausible {}: expected {} ({})",
            r.name,
            r.range_text(),
            r.why
        ))
    }
}

/// The README's table of the rules (Markdown).
pub fn markdown_table() -> String {
    let mut s = String::from("| quantity | plausible range | why |\n|---|---|---|\n");
    for r in RULES {
        s.push_str(&format!("| {} | {} | {} |\n", r.name, r.range_text(), r.why));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_quantity_has_one_rule_with_a_sane_range() {
        for r in RULES {
            assert_eq!(
                RULES.iter().filter(|x| x.quantity == r.quantity).count(),
                1,
                "{}",
                r.name
            );
            assert!(r.low < r.high && r.low.is_finite(), "{}", r.name);
            assert!(std::ptr::eq(rule(r.quantity), r));
        }
    }

    #[test]
    fn the_reported_bad_inputs_are_refused_with_their_range() {
        // 65 Pa absolute (a bare "65" meant as psi), a 1e308 L tank, 5 m contraction.
        let e = check(Quantity::SourcePressure, 65.0).unwrap_err();
        assert!(e.contains("0.065 kPa abs") && e.contains("1 to 10000 kPa abs"), "{e}");
        let e = check(Quantity::TankVolume, 1e305).unwrap_err();
        assert!(
            e.contains("1.000e308 L") && e.contains("tank volume") && e.contains("0.001 to 1000 L"),
            "{e}"
        );
        assert!(check(Quantity::Contraction, 5.0).is_err());
        assert!(check(Quantity::MuscleForce, 1.5e6).unwrap_err().contains("1500 kN"));
        assert!(check(Quantity::TankVolume, f64::NAN).is_err());
        // 1e308 m in mm overflows: shown in SI instead of "inf mm".
        assert!(
            check(Quantity::TubeDiameter, 1e308)
                .unwrap_err()
                .starts_with("1e308 (SI)")
        );
        // 400 "psi" that was kPa data: 2.76 MPa gauge.
        assert!(check(Quantity::MusclePressure, 400.0 * 6894.757).is_err());
        // The thesis robot's values pass.
        assert_eq!(check(Quantity::SourcePressure, ATM + 448e3), Ok(ATM + 448e3));
        assert!(check(Quantity::MusclePressure, 620e3).is_ok());
        assert!(check(Quantity::TankVolume, 1.1e-3).is_ok());
        assert!(check(Quantity::Roughness, 1.5e-6).is_ok());
        assert!(check(Quantity::DeadVolume, 0.0).is_ok());
    }

    #[test]
    fn the_markdown_table_lists_every_rule() {
        let t = markdown_table();
        assert_eq!(t.lines().count(), RULES.len() + 2);
        assert!(t.contains("| tank volume | 0.001 to 1000 L |"), "{t}");
    }
}

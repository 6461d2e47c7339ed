//! Checks against analytic or independent references, and the verdict each one reaches.

use serde::{Deserialize, Serialize};

/// What a check concluded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within the tolerance of its reference.
    Pass,
    /// Outside the tolerance, or the run it needed stopped.
    Fail,
    /// The file declared an outcome (e.g. "does not converge") and it happened.
    ExpectedMet,
    /// The file declared an outcome and it did not happen.
    ExpectedNotMet,
    /// No analytic reference applies: the measured value is shown, nothing is judged.
    NoReference,
    /// A result that answers a question rather than meets a tolerance (a tuning target
    /// outside the mapped range).
    Answer,
}

impl Verdict {
    /// True unless the result is not what its file says it should be.
    pub fn is_ok(self) -> bool {
        !matches!(self, Self::Fail | Self::ExpectedNotMet)
    }

    /// The word the report prints.
    pub fn word(self) -> &'static str {
        match self {
            Self::Pass => "PASS",
            Self::Fail => "FAIL",
            Self::ExpectedMet => "expected outcome met",
            Self::ExpectedNotMet => "expected outcome NOT met",
            Self::NoReference => "no reference",
            Self::Answer => "answer",
        }
    }

    /// The verdict of several: any failure fails; otherwise passes and expected outcomes
    /// rank above answers and rows without a reference.
    pub fn combine(verdicts: impl IntoIterator<Item = Verdict>) -> Verdict {
        let all: Vec<Verdict> = verdicts.into_iter().collect();
        let first = |v: Verdict| all.contains(&v);
        if first(Self::Fail) {
            Self::Fail
        } else if first(Self::ExpectedNotMet) {
            Self::ExpectedNotMet
        } else if first(Self::Pass) {
            Self::Pass
        } else if first(Self::ExpectedMet) {
            Self::ExpectedMet
        } else if first(Self::Answer) {
            Self::Answer
        } else {
            Self::NoReference
        }
    }
}

/// One check of a measured value against a reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// What is checked, e.g. "G'' = mu*omega at omega = 10".
    pub check: String,
    /// The measured value (None when the run failed).
    pub measured: Option<f64>,
    /// The reference value.
    pub reference: Option<f64>,
    /// The error the tolerance applies to (relative unless `note` says otherwise).
    pub error: Option<f64>,
    /// The largest |error| that passes, where the check has one.
    pub tolerance: Option<f64>,
    /// What the check concluded.
    pub verdict: Verdict,
    /// What failed and by how much, the diagnostic of a run that stopped, or how the error is
    /// defined.
    #[serde(default)]
    pub note: Option<String>,
}

impl Check {
    /// `measured` against `reference` by relative error, |m/r − 1| ≤ `tolerance`.
    pub fn relative(
        check: impl Into<String>,
        measured: Option<f64>,
        reference: f64,
        tolerance: f64,
    ) -> Self {
        let error = measured
            .filter(|m| m.is_finite())
            .map(|m| m / reference - 1.0);
        Self::from_error(check, measured, Some(reference), error, tolerance)
    }

    /// A check whose error the caller computed (e.g. G′ against |G*|).
    pub fn from_error(
        check: impl Into<String>,
        measured: Option<f64>,
        reference: Option<f64>,
        error: Option<f64>,
        tolerance: f64,
    ) -> Self {
        let error = error.filter(|e| e.is_finite());
        let pass = error.is_some_and(|e| e.abs() <= tolerance);
        let note = match error {
            Some(e) if !pass => Some(format!(
                "error {:+.3}% is outside ±{}%",
                100.0 * e,
                100.0 * tolerance
            )),
            None => Some("no measurement: the run did not produce one".into()),
            _ => None,
        };
        Self {
            check: check.into(),
            measured: measured.filter(|m| m.is_finite()),
            reference,
            error,
            tolerance: Some(tolerance),
            verdict: if pass { Verdict::Pass } else { Verdict::Fail },
            note,
        }
    }

    /// A check with no reference value or tolerance, reaching `verdict`.
    pub fn judged(
        check: impl Into<String>,
        measured: Option<f64>,
        verdict: Verdict,
        note: impl Into<String>,
    ) -> Self {
        Self {
            check: check.into(),
            measured: measured.filter(|m| m.is_finite()),
            reference: None,
            error: None,
            tolerance: None,
            verdict,
            note: Some(note.into()),
        }
    }

    /// A condition rather than an error against a tolerance.
    pub fn holds(
        check: impl Into<String>,
        measured: Option<f64>,
        pass: bool,
        note: impl Into<String>,
    ) -> Self {
        let verdict = if pass { Verdict::Pass } else { Verdict::Fail };
        Self::judged(check, measured, verdict, note)
    }

    /// A measured value with no analytic reference to judge it by.
    pub fn unreferenced(
        check: impl Into<String>,
        measured: Option<f64>,
        note: impl Into<String>,
    ) -> Self {
        Self::judged(check, measured, Verdict::NoReference, note)
    }

    /// A measured value beside a reference that does not hold for it here: shown with its
    /// error, not judged (`why` says why the reference is out of its range).
    pub fn reported(
        check: impl Into<String>,
        measured: Option<f64>,
        reference: f64,
        error: Option<f64>,
        why: impl Into<String>,
    ) -> Self {
        Self {
            reference: Some(reference),
            error: error.filter(|e| e.is_finite()),
            ..Self::judged(check, measured, Verdict::NoReference, why)
        }
    }

    /// A run that stopped before it measured anything: a failure carrying its diagnostic.
    pub fn stopped(check: impl Into<String>, diagnostic: &str) -> Self {
        Self::holds(check, None, false, format!("the run stopped: {diagnostic}"))
    }

    /// The same check with `note` in front of any note it had (a run's diagnostic).
    pub fn with_note(mut self, note: impl Into<String>) -> Self {
        let note = note.into();
        self.note = Some(match self.note.take() {
            Some(old) if !old.is_empty() => format!("{note}; {old}"),
            _ => note,
        });
        self
    }

    /// The same check judged against a declared expectation instead: met when `met`.
    pub fn expected(mut self, met: bool, reason: &str) -> Self {
        self.verdict = if met {
            Verdict::ExpectedMet
        } else {
            Verdict::ExpectedNotMet
        };
        self.note = Some(format!(
            "{}: {reason}",
            if met {
                "expected and met"
            } else {
                "expected but NOT met"
            }
        ));
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tolerance_splits_pass_from_fail_and_the_fail_says_by_how_much() {
        let c = Check::relative("x", Some(1.04), 1.0, 0.05);
        assert_eq!(c.verdict, Verdict::Pass);
        assert!((c.error.unwrap() - 0.04).abs() < 1e-12);
        let f = Check::relative("x", Some(1.06), 1.0, 0.05);
        assert_eq!(f.verdict, Verdict::Fail);
        assert!(f.note.unwrap().contains("+6.000%"));
        let none = Check::relative("x", None, 1.0, 0.05);
        assert_eq!(none.verdict, Verdict::Fail);
        assert!(none.error.is_none());
        assert_eq!(
            Check::relative("x", Some(f64::NAN), 1.0, 0.05).verdict,
            Verdict::Fail
        );
    }

    #[test]
    fn verdicts_combine_failures_first() {
        use Verdict::*;
        assert_eq!(Verdict::combine([Pass, NoReference]), Pass);
        assert_eq!(Verdict::combine([Pass, ExpectedMet, Fail]), Fail);
        assert_eq!(Verdict::combine([ExpectedNotMet, Pass]), ExpectedNotMet);
        assert_eq!(Verdict::combine([]), NoReference);
        assert_eq!(Verdict::combine([Answer, NoReference]), Answer);
        assert!(ExpectedMet.is_ok() && !ExpectedNotMet.is_ok() && NoReference.is_ok());
    }
}

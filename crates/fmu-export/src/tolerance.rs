//! The integrator tolerance of a model that integrates inside `doStep`, with the
//! precedence every model of this project uses (docs/fmi.md): the `relativeTolerance`
//! the user set explicitly, else the master's experiment tolerance
//! (`fmi2SetupExperiment` / `fmi3EnterInitializationMode`) if it gave one, else the
//! parameter's start value.

use crate::state::{StateError, StateReader, StateWriter};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    parameter: f64,
    explicit: bool,
    master: Option<f64>,
}

impl Default for Tolerance {
    /// 1e-6 until the table's start value is applied.
    fn default() -> Self {
        Self::new(1e-6)
    }
}

impl Tolerance {
    pub const fn new(start: f64) -> Self {
        Self {
            parameter: start,
            explicit: false,
            master: None,
        }
    }

    /// The user set the tolerance parameter: it wins from now on.
    pub fn set_parameter(&mut self, value: f64) {
        self.parameter = value;
        self.explicit = true;
    }

    /// The value of the tolerance parameter (what a get of it returns).
    pub fn parameter(&self) -> f64 {
        self.parameter
    }

    /// The master's experiment tolerance, if defined.
    pub fn set_master(&mut self, tolerance: Option<f64>) {
        self.master = tolerance;
    }

    /// The tolerance in force.
    pub fn value(&self) -> f64 {
        if self.explicit {
            self.parameter
        } else {
            self.master.unwrap_or(self.parameter)
        }
    }

    pub fn save(&self, w: &mut StateWriter) {
        w.f64(self.parameter);
        w.bool(self.explicit);
        w.bool(self.master.is_some());
        w.f64(self.master.unwrap_or(0.0));
    }

    pub fn load(r: &mut StateReader) -> Result<Self, StateError> {
        let parameter = r.finite_f64("relativeTolerance")?;
        let explicit = r.bool("relativeTolerance explicit")?;
        let has_master = r.bool("master tolerance defined")?;
        let master = r.finite_f64("master tolerance")?;
        Ok(Self {
            parameter,
            explicit,
            master: has_master.then_some(master),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence_explicit_then_master_then_start() {
        let mut t = Tolerance::new(1e-6);
        assert_eq!(t.value(), 1e-6);
        t.set_master(Some(1e-4));
        assert_eq!(t.value(), 1e-4);
        t.set_parameter(1e-9);
        assert_eq!(t.value(), 1e-9);
        t.set_master(Some(1e-3));
        assert_eq!((t.value(), t.parameter()), (1e-9, 1e-9));
    }

    #[test]
    fn save_load_round_trip() {
        let mut t = Tolerance::new(1e-6);
        t.set_master(Some(2e-5));
        let mut w = StateWriter::new();
        t.save(&mut w);
        let bytes = w.into_payload();
        let mut r = StateReader::new(&bytes);
        assert_eq!(Tolerance::load(&mut r).unwrap(), t);
        r.finish().unwrap();
    }
}

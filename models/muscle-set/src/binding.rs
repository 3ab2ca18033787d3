//! The set's [`Binding`]: the shared `relativeTolerance`, then each muscle's unit through
//! its generated [`UnitBinding`] on the local value reference (no search: the layout
//! is arithmetic, [`fmu_export::Repeat`]).

use super::*;

/// Muscle `i`'s unit at its start values: the unit table's, then the set's (the rows
/// of `info`), its derived constants refreshed.
pub(crate) fn unit_at_start(i: usize, info: &ModelInfo) -> Unit {
    let mut u = Unit::default();
    u.apply_starts();
    for row in &VARIABLES {
        let Some(v) = info.variable(repeated::vr(i, row.value_reference)) else {
            continue;
        };
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            continue;
        }
        if let Some(s) = v.start {
            let local = row.value_reference;
            if !u.bound_set_f64(local, s) {
                u.bound_set_int(local, s as i64);
            }
        }
    }
    u.refresh();
    u
}

/// The checks of a set call for a loaded value of muscle `muscle`'s variable (`probe`:
/// a unit at its defaults, for the parameters' physical rules).
struct Check<'a> {
    muscle: &'a str,
    probe: &'a Unit,
}

impl Check<'_> {
    fn problem(&self, vr: u32, value: f64) -> Result<&'static VariableInfo, StateError> {
        let row = unit_row(vr).ok_or(StateError::Invalid {
            field: "value reference",
            reason: format!("{vr} is no variable of a muscle"),
        })?;
        let why = fmu_export::range_problem(row, value)
            .or_else(|| self.probe.check_set(row, value).err());
        match why {
            None => Ok(row),
            Some(why) => Err(StateError::Invalid {
                field: row.name,
                reason: format!("{}.{} = {value} {why}", self.muscle, row.name),
            }),
        }
    }
}

impl LoadCheck for Check<'_> {
    fn f64(&mut self, vr: u32, value: f64) -> Result<f64, StateError> {
        self.problem(vr, value).map(|_| value)
    }
    fn int(&mut self, vr: u32, value: i64) -> Result<i64, StateError> {
        self.problem(vr, value as f64).map(|_| value)
    }
}

impl MuscleSet {
    /// Muscle i and the local value reference of a unit variable.
    pub(crate) fn local(vr: u32) -> Option<(usize, u32)> {
        Self::info().repeat?.unit_of(vr)
    }
}

impl Binding for MuscleSet {
    fn info() -> &'static ModelInfo {
        layout().map_or(&MODEL_INFO, |l| l.info)
    }

    fn prepare(resources: Option<&Path>, token: &str) -> Result<(), String> {
        if let Some(l) = layout() {
            // One table per loaded library (its variable table is process-wide); every
            // instance's resources are still checked, so another set's table is refused.
            return if l.token == token {
                crate::read_table(resources, token).map(|_| ())
            } else {
                Err(format!(
                    "this loaded MuscleSet library already serves the set with token {}; \
                     instantiation token {token} is another set (load that FMU's own copy \
                     of the library)",
                    l.token
                ))
            };
        }
        let l = load_layout(resources, token)?;
        // A concurrent first instantiation may have won: the same table or refused.
        let won = LAYOUT.get_or_init(|| l);
        if won.token == token {
            Ok(())
        } else {
            Err(format!(
                "another set ({}) was loaded concurrently",
                won.token
            ))
        }
    }

    // the set's own table (MuscleSet.toml) declares them; the package tool writes the same
    const CAPABILITIES: Capabilities = CAPABILITIES;

    fn apply_starts(&mut self) {
        self.tolerance = Tolerance::new(start::RELATIVE_TOLERANCE);
        match layout() {
            Some(l) => self.units.clone_from(&l.starts),
            None => self.units.clear(),
        }
    }

    fn bound_get_f64(&self, vr: u32) -> Option<f64> {
        if vr == vr::RELATIVE_TOLERANCE {
            return Some(self.tolerance.parameter());
        }
        let (i, local) = Self::local(vr)?;
        self.units[i].bound_get_f64(local)
    }

    fn bound_set_f64(&mut self, vr: u32, value: f64) -> bool {
        if vr == vr::RELATIVE_TOLERANCE {
            self.tolerance.set_parameter(value);
            return true;
        }
        Self::local(vr).is_some_and(|(i, local)| self.units[i].bound_set_f64(local, value))
    }

    fn bound_get_int(&self, vr: u32) -> Option<i64> {
        let (i, local) = Self::local(vr)?;
        self.units[i].bound_get_int(local)
    }

    fn bound_set_int(&mut self, vr: u32, value: i64) -> bool {
        Self::local(vr).is_some_and(|(i, local)| self.units[i].bound_set_int(local, value))
    }

    fn bound_get_bool(&self, vr: u32) -> Option<bool> {
        let (i, local) = Self::local(vr)?;
        self.units[i].bound_get_bool(local)
    }

    fn bound_set_bool(&mut self, vr: u32, value: bool) -> bool {
        Self::local(vr).is_some_and(|(i, local)| self.units[i].bound_set_bool(local, value))
    }

    fn tolerance_mut(&mut self) -> Option<&mut Tolerance> {
        Some(&mut self.tolerance)
    }

    /// The tolerance, then every muscle's bound parameters and inputs.
    fn save_bound(&self, w: &mut StateWriter) {
        w.put(&self.tolerance);
        for u in &self.units {
            u.save_bound(w);
        }
    }

    fn load_bound(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        self.load_bound_at(Self::STATE_VERSION, r)
    }

    fn load_bound_at(&mut self, _version: u32, r: &mut StateReader) -> Result<(), StateError> {
        self.tolerance = r.get("relativeTolerance")?;
        let probe = Unit::default();
        for (u, name) in self.units.iter_mut().zip(muscle_names()) {
            let mut check = Check {
                muscle: name,
                probe: &probe,
            };
            u.load_bound_at(<Unit as UnitBinding>::STATE_VERSION, r, &mut check)?;
        }
        Ok(())
    }

    fn input_derivative(
        &mut self,
        var: &VariableInfo,
        order: i32,
        value: f64,
    ) -> Result<Option<u32>, String> {
        let (i, v) = self
            .unit_var(var.value_reference)
            .ok_or_else(|| format!("input derivatives are not accepted for '{}'", var.name))?;
        let to = self.units[i].input_derivative(v, order, value)?;
        Ok(to.map(|local| repeated::vr(i, local)))
    }

    /// Layout 1 of the set's state: the units' own fields in muscle order.
    const STATE_VERSION: u32 = 1;

    fn save_fields(&self, w: &mut StateWriter) {
        for u in &self.units {
            u.save_fields(w);
        }
    }

    fn load_fields(&mut self, r: &mut StateReader) -> Result<(), StateError> {
        for u in &mut self.units {
            u.load_fields(r)?;
        }
        Ok(())
    }

    fn dispatch_output_derivative(
        &mut self,
        var: &VariableInfo,
        order: i32,
    ) -> Result<f64, String> {
        if order != 1 {
            return Err(format!(
                "order {order} is not provided (maxOutputDerivativeOrder = 1)"
            ));
        }
        self.get_output_derivative(var, order)
    }

    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        Some(self)
    }

    fn directional_derivatives(&self) -> Option<&dyn DirectionalDerivatives> {
        Some(self)
    }
}

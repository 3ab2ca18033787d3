//! Many units' elastic steps together (docs/batched.md): the units with the elastic
//! tendon and the activation input whose solver would try the whole communication step
//! at once are taken [`LANES`] at a time through one RODAS4 attempt
//! ([`stiff_ode::lanes::attempt`]) on the laws written over lanes
//! ([`hill_physics::Kernel::gather`]), on the instruction set [`Batch::isa`] names.
//! A lane's attempt is the scalar one bit for bit; a lane whose attempt fails, and every
//! other unit, takes [`Unit::step`]. Nothing is allocated per step once the buffers
//! have grown to the number of units.

use hill_physics::{Evolution, ForceVelocityLaw, Kernel};
use lanes::{Isa, LaneTask, Lanes, Real, LANES};
use stiff_ode::lanes::{accept, attempt, whole_step_first, LaneSystem};
use stiff_ode::Options;

use crate::{ActivationDynamics, StepError, StepPlan, Tendon, Unit};

/// dLM/dt = f(t, LM) by (3.38) for a chunk (as `ode::ElasticOde` for one unit).
struct ElasticLanes {
    k: Kernel<Lanes>,
    t0: f64,
    l0: Lanes,
    l_dot: Lanes,
    a: Lanes,
}

impl ElasticLanes {
    #[inline(always)]
    fn l_at(&self, t: f64) -> Lanes {
        self.l0 + self.l_dot * Lanes::splat(t - self.t0)
    }
}

impl LaneSystem<Lanes> for ElasticLanes {
    #[inline(always)]
    fn rhs(&mut self, t: f64, y: Lanes) -> Lanes {
        self.k.velocity(y, self.l_at(t), self.a)
    }

    #[inline(always)]
    fn rhs_and_jacobian(&mut self, t: f64, y: Lanes) -> (Lanes, Lanes, Lanes) {
        let (v, d_lm, d_l) = self.k.velocity_and_partials(y, self.l_at(t), self.a);
        (v, d_lm, d_l * self.l_dot)
    }
}

/// One chunk's attempt and the evolution law at its end (for the outputs), compiled
/// per instruction set ([`Isa::run`]).
struct Chunk<'a> {
    sys: &'a mut ElasticLanes,
    atol: Lanes,
    t: f64,
    h: f64,
    y: Lanes,
    l_end: Lanes,
}

impl LaneTask for Chunk<'_> {
    type Output = (stiff_ode::lanes::Attempt<Lanes>, Evolution<Lanes>);
    #[inline(always)]
    fn run(self) -> Self::Output {
        let opts = Options::new(0.0, 0.0);
        let r = attempt(self.sys, &opts, self.atol, self.t, self.t + self.h, self.y);
        let e = self.sys.k.evolution(r.y_new, self.l_end, self.sys.a);
        (r, e)
    }
}

/// What the lane attempt left for one unit.
#[derive(Debug, Clone, Copy, Default)]
pub struct Prestep {
    /// The attempt was made and accepted: `lm` and `err` are the step's, `end` the
    /// evolution law at the step's end (LM = lm, L at its end value).
    pub done: bool,
    pub lm: f64,
    pub err: f64,
    pub end: Option<Evolution>,
}

/// The fewest muscles a chunk is run for: a chunk costs about what 2 (AVX-512) to 4
/// (baseline) scalar steps cost (`bash scripts/bench.sh --sets`, N = 1: a chunk with one
/// muscle is 1.4–2.3× slower than its scalar step), so a group's last chunk with fewer
/// muscles takes the scalar path (the same results either way).
pub const MIN_LANES: usize = 4;

const NOT_DONE: Prestep = Prestep {
    done: false,
    lm: 0.0,
    err: 0.0,
    end: None,
};

/// The chunk path and the buffers of [`Batch::attempt`], kept between steps.
#[derive(Debug, Clone)]
pub struct Batch {
    /// the instruction set of the chunks; None: every unit on its own ([`Unit::step`])
    pub isa: Option<Isa>,
    pre: Vec<Prestep>,
    chunk: Vec<(usize, StepPlan)>,
    /// units taken through lanes in the last step (for the bench and tests)
    pub laned: usize,
}

impl Default for Batch {
    /// The path `HILLMUSCLE_ISA` names, by default the best this CPU runs
    /// ([`Isa::from_env`]).
    fn default() -> Self {
        Batch::new(Isa::from_env())
    }
}

impl Batch {
    pub fn new(isa: Option<Isa>) -> Self {
        Batch {
            isa,
            pre: Vec::new(),
            // a chunk never holds more than LANES: allocated here, not in a step
            chunk: Vec::with_capacity(LANES),
            laned: 0,
        }
    }

    /// The lane attempts of every eligible unit of `units` over [t, t + h].
    pub fn attempt(&mut self, units: &[Unit], t: f64, h: f64, rtol: f64) {
        self.pre.clear();
        self.pre.resize(units.len(), Prestep::default());
        self.laned = 0;
        let Some(isa) = self.isa else {
            return;
        };
        for law in [
            ForceVelocityLaw::Thesis,
            ForceVelocityLaw::EccentricSaturating,
        ] {
            self.chunk.clear();
            for (i, u) in units.iter().enumerate() {
                if u.kernel.law() != law {
                    continue;
                }
                if let Some(plan) = eligible(u, t, h, rtol) {
                    self.chunk.push((i, plan));
                    if self.chunk.len() == LANES {
                        self.run_chunk(isa, units, t, h, rtol);
                        self.chunk.clear();
                    }
                }
            }
            if !self.chunk.is_empty() {
                self.run_chunk(isa, units, t, h, rtol);
            }
        }
    }

    /// The attempt of unit `i` (after [`Batch::attempt`]).
    pub fn prestep(&self, i: usize) -> &Prestep {
        self.pre.get(i).unwrap_or(&NOT_DONE)
    }

    fn run_chunk(&mut self, isa: Isa, units: &[Unit], t: f64, h: f64, rtol: f64) {
        let n = self.chunk.len();
        if n < MIN_LANES {
            // fewer muscles than a chunk's cost is worth: they take the scalar step
            return;
        }
        // a short chunk repeats its last unit in the spare lanes (results unused)
        let (idx, plans): ([usize; LANES], [StepPlan; LANES]) = (
            std::array::from_fn(|j| self.chunk[j.min(n - 1)].0),
            std::array::from_fn(|j| self.chunk[j.min(n - 1)].1),
        );
        let us: [&Unit; LANES] = idx.map(|i| &units[i]);
        let mut sys = ElasticLanes {
            k: Kernel::gather(&us.map(|u| &u.kernel)),
            t0: t,
            l0: Lanes::from_fn(|j| plans[j].l_start),
            l_dot: Lanes::from_fn(|j| plans[j].l_dot),
            a: Lanes::from_fn(|j| us[j].a_input),
        };
        let atol = Lanes::from_fn(|j| us[j].lm_tolerance(rtol));
        let y = Lanes::from_fn(|j| us[j].lm);
        let l_end = Lanes::from_fn(|j| plans[j].l_end);
        let (r, e) = isa.run(Chunk {
            sys: &mut sys,
            atol,
            t,
            h,
            y,
            l_end,
        });
        for (j, &i) in idx.iter().enumerate().take(n) {
            if r.ok[j] != 0 {
                self.pre[i] = Prestep {
                    done: true,
                    lm: r.y_new.lane(j),
                    err: r.err.lane(j),
                    end: Some(e.lane(j)),
                };
                self.laned += 1;
            }
        }
    }
}

/// The step's plan if `u`'s step is one RODAS4 attempt over [t, t + h] that lanes can
/// take.
fn eligible(u: &Unit, t: f64, h: f64, rtol: f64) -> Option<StepPlan> {
    let laned = u.tendon == Tendon::Elastic
        && u.activation.mode == ActivationDynamics::None
        && whole_step_first(
            &u.integration.solver,
            &Options::new(0.0, u.lm_tolerance(rtol)),
            t,
            t + h,
        );
    laned.then(|| u.plan(h).ok()).flatten()
}

impl Unit {
    /// [`Unit::step`], taking the lane attempt `pre` when it was accepted: the same
    /// result bit for bit (tested in crates/muscle-unit/tests/batch.rs).
    pub fn step_with(
        &mut self,
        pre: &Prestep,
        t: f64,
        h: f64,
        rtol: f64,
    ) -> Result<bool, StepError> {
        if !pre.done {
            return self.step(t, h, rtol);
        }
        let plan: StepPlan = self.plan(h)?;
        let opts = Options::new(0.0, self.lm_tolerance(rtol));
        // the elastic ODE's Jacobian is analytic: no extra RHS evaluations
        let (solver, stats) = accept(&self.integration.solver, &opts, (t, t + h), pre.err, 0);
        self.lm = pre.lm;
        self.integration.record(solver, stats);
        self.finish(plan, h)?;
        Ok(true)
    }

    /// [`Unit::update_outputs`] after [`Unit::step_with`]: from the lanes' evaluation at
    /// the step's end when it is the one the unit would make (the fibre was not carried
    /// along since), else computed here.
    pub fn update_outputs_after(&mut self, pre: &Prestep) {
        let e = pre
            .end
            .as_ref()
            .filter(|_| pre.done && self.lm.to_bits() == pre.lm.to_bits());
        self.update_outputs_from(e);
    }
}

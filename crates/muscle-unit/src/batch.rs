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
use stiff_ode::lanes::{
    accept, accept_lanes, accepted_stats, attempt, whole_step_first, LaneState, LaneSystem,
};
use stiff_ode::{Options, SolverState};

use crate::{ActivationDynamics, StepError, StepPlan, Tendon, Unit};

/// dLM/dt = f(t, LM) by (3.38) for a chunk (as `ode::ElasticOde` for one unit).
struct ElasticLanes<'a> {
    k: &'a Kernel<Lanes>,
    t0: f64,
    l0: Lanes,
    l_dot: Lanes,
    a: Lanes,
}

impl ElasticLanes<'_> {
    #[inline(always)]
    fn l_at(&self, t: f64) -> Lanes {
        self.l0 + self.l_dot * Lanes::splat(t - self.t0)
    }
}

impl LaneSystem<Lanes> for ElasticLanes<'_> {
    #[inline(always)]
    fn rhs(&mut self, t: f64, y: Lanes) -> Lanes {
        self.k.velocity(y, self.l_at(t), self.a)
    }

    #[inline(always)]
    fn rhs_and_jacobian(&mut self, t: f64, y: Lanes) -> (Lanes, Lanes, Lanes) {
        let (v, d_lm, d_l) = self.k.velocity_and_partials(y, self.l_at(t), self.a);
        (v, d_lm, d_l * self.l_dot)
    }

    /// As `ode::ElasticOde`'s (a chunk's lanes share their law).
    #[inline(always)]
    fn switch(&self, _y: Lanes, lm_dot: Lanes) -> Lanes {
        self.k.kink_switch(lm_dot)
    }
}

/// One chunk's attempt, the solver states after it and the evolution law at its end
/// (for the outputs), written into the units' [`Prestep`]s; compiled per instruction
/// set ([`Isa::run`]). Returns the number of lanes accepted.
struct Chunk<'a> {
    sys: ElasticLanes<'a>,
    atol: Lanes,
    t: f64,
    h: f64,
    y: Lanes,
    l_end: Lanes,
    solver: LaneState<Lanes>,
    /// the first `n` lanes are units `idx[..n]` with their plans
    idx: &'a [usize; LANES],
    plans: &'a [StepPlan; LANES],
    n: usize,
    pre: &'a mut [Prestep],
}

impl LaneTask for Chunk<'_> {
    type Output = usize;
    #[inline(always)]
    fn run(mut self) -> usize {
        let opts = Options::new(0.0, 0.0);
        let span = (self.t, self.t + self.h);
        let r = attempt(&mut self.sys, &opts, self.atol, span.0, span.1, self.y);
        let e = self.sys.k.evolution(r.y_new, self.l_end, self.sys.a);
        // the controller's constants do not depend on the tolerances
        let s = accept_lanes(&self.solver, &opts, span, r.err);
        let mut laned = 0;
        for j in 0..self.n {
            if r.ok[j] != 0 {
                self.pre[self.idx[j]] = Prestep {
                    done: true,
                    lm: r.y_new.lane(j),
                    err: r.err.lane(j),
                    solver: s.map(|s| SolverState {
                        h_next: s.h_next.lane(j),
                        h_acc: s.h_acc.lane(j),
                        err_acc: s.err_acc.lane(j),
                    }),
                    plan: self.plans[j],
                    end: Some(e.lane(j)),
                };
                laned += 1;
            }
        }
        laned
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
    /// The solver state after the step ([`accept`]'s, computed over the lanes by
    /// [`accept_lanes`]); None: [`Unit::step_with`] computes it.
    pub solver: Option<SolverState>,
    /// the inputs' hold over the step ([`Unit::plan`] when the attempt was made)
    pub(crate) plan: StepPlan,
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
    solver: None,
    plan: StepPlan {
        l_start: 0.0,
        l_dot: 0.0,
        l_end: 0.0,
    },
    end: None,
};

/// A chunk's gathered constants and the ids of the kernels they came from.
#[derive(Debug, Clone)]
struct Gathered {
    ids: [u64; LANES],
    k: Kernel<Lanes>,
}

/// The chunk path and the buffers of [`Batch::attempt`], kept between steps.
#[derive(Debug, Clone)]
pub struct Batch {
    /// the instruction set of the chunks; None: every unit on its own ([`Unit::step`])
    pub isa: Option<Isa>,
    pre: Vec<Prestep>,
    /// the chunk being filled, one per force–velocity law (a chunk holds one law)
    chunks: [Vec<(usize, StepPlan)>; 2],
    /// the gathered constants of the chunks, in the order they run in a step: kept
    /// while a chunk's kernels stay the same ([`Kernel::id`]), as they do from step to
    /// step unless a parameter changes or a unit leaves or joins a chunk
    kernels: Vec<Gathered>,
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
            chunks: [Vec::with_capacity(LANES), Vec::with_capacity(LANES)],
            kernels: Vec::new(),
            laned: 0,
        }
    }

    /// The lane attempts of every eligible unit of `units` over [t, t + h]. The
    /// [`Prestep`]s hold until one of the units changes (they are for
    /// [`Unit::step_with`] on the units as they are now).
    pub fn attempt(&mut self, units: &[Unit], t: f64, h: f64, rtol: f64) {
        if self.pre.len() != units.len() {
            self.pre.resize(units.len(), NOT_DONE);
            // room for every chunk a step can run (at least MIN_LANES units each, one
            // short chunk per law), so no later step allocates
            let most = units.len() / MIN_LANES + 2;
            self.kernels
                .reserve(most.saturating_sub(self.kernels.len()));
        }
        for p in &mut self.pre {
            // the rest is written where a lane is accepted
            p.done = false;
            p.end = None;
        }
        self.laned = 0;
        let Some(isa) = self.isa else {
            return;
        };
        // one pass over the units; each law's chunk runs when it is full
        let mut slot = 0;
        for (i, u) in units.iter().enumerate() {
            let Some(plan) = eligible(u, t, h, rtol) else {
                continue;
            };
            let c = match u.kernel.law() {
                ForceVelocityLaw::Thesis => 0,
                ForceVelocityLaw::EccentricSaturating => 1,
            };
            self.chunks[c].push((i, plan));
            if self.chunks[c].len() == LANES {
                self.run_chunk(c, isa, units, (t, h, rtol), &mut slot);
            }
        }
        for c in 0..self.chunks.len() {
            if !self.chunks[c].is_empty() {
                self.run_chunk(c, isa, units, (t, h, rtol), &mut slot);
            }
        }
    }

    /// The attempt of unit `i` (after [`Batch::attempt`]).
    pub fn prestep(&self, i: usize) -> &Prestep {
        self.pre.get(i).unwrap_or(&NOT_DONE)
    }

    /// Runs chunk `c` (and empties it).
    fn run_chunk(
        &mut self,
        c: usize,
        isa: Isa,
        units: &[Unit],
        (t, h, rtol): (f64, f64, f64),
        slot: &mut usize,
    ) {
        let chunk = &mut self.chunks[c];
        let n = chunk.len();
        if n < MIN_LANES {
            // fewer muscles than a chunk's cost is worth: they take the scalar step
            chunk.clear();
            return;
        }
        // a short chunk repeats its last unit in the spare lanes (results unused)
        let (idx, plans): ([usize; LANES], [StepPlan; LANES]) = (
            std::array::from_fn(|j| chunk[j.min(n - 1)].0),
            std::array::from_fn(|j| chunk[j.min(n - 1)].1),
        );
        chunk.clear();
        let us: [&Unit; LANES] = idx.map(|i| &units[i]);
        let k = gathered(&mut self.kernels, *slot, &us);
        *slot += 1;
        let solver = |f: fn(&SolverState) -> f64| Lanes::from_fn(|j| f(&us[j].integration.solver));
        let chunk = Chunk {
            sys: ElasticLanes {
                k,
                t0: t,
                l0: Lanes::from_fn(|j| plans[j].l_start),
                l_dot: Lanes::from_fn(|j| plans[j].l_dot),
                a: Lanes::from_fn(|j| us[j].a_input),
            },
            atol: Lanes::from_fn(|j| us[j].lm_tolerance(rtol)),
            t,
            h,
            y: Lanes::from_fn(|j| us[j].lm),
            l_end: Lanes::from_fn(|j| plans[j].l_end),
            solver: LaneState {
                h_next: solver(|s| s.h_next),
                h_acc: solver(|s| s.h_acc),
                err_acc: solver(|s| s.err_acc),
            },
            idx: &idx,
            plans: &plans,
            n,
            pre: &mut self.pre,
        };
        self.laned += isa.run(chunk);
    }
}

/// The gathered constants of the chunk of `us` in `slot`: the ones kept there when they
/// came from the same kernels, else gathered now (a slot is allocated only the first
/// time a step runs that many chunks).
fn gathered<'a>(
    kernels: &'a mut Vec<Gathered>,
    slot: usize,
    us: &[&Unit; LANES],
) -> &'a Kernel<Lanes> {
    let ids = us.map(|u| u.kernel.id());
    let gather = || Kernel::gather(&us.map(|u| &u.kernel));
    if slot == kernels.len() {
        kernels.push(Gathered { ids, k: gather() });
    } else if kernels[slot].ids != ids {
        kernels[slot] = Gathered { ids, k: gather() };
    }
    &kernels[slot].k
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
        // the elastic ODE's Jacobian is analytic: no extra RHS evaluations
        let (solver, stats) = match pre.solver {
            // only the method counts there (its stages)
            Some(s) => (s, accepted_stats(&Options::new(0.0, 0.0), 0)),
            None => {
                let opts = Options::new(0.0, self.lm_tolerance(rtol));
                accept(&self.integration.solver, &opts, (t, t + h), pre.err, 0)
            }
        };
        self.lm = pre.lm;
        self.integration.record(solver, stats);
        self.finish(pre.plan, h)?;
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

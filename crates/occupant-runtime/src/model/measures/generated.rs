//! The kernel's generated measures (`Kernel::dynamics_measures`), the fast path: every
//! measure, its gradient on its joint's columns and the squared radius of its `atan2`
//! in the same pass over q as G and f_free. When a radius is at or below
//! [`SINGULAR_RADIUS2`] the generated gradient does not exist there and the caller
//! overwrites the outputs with the guarded measures.

use super::limits::{SINGULAR_RADIUS2, wrap};
use super::{ElasticReference, MeasureSet};
use crate::kernel::{Kernel, MeasureOutputs, Parameters};

/// Buffers of the generated measures.
#[derive(Clone, Debug)]
pub(super) struct Generated {
    /// The elastic reference, flat: c(0) per torso joint, n(0), u(0).
    r0: Vec<f64>,
    radius: Vec<f64>,
    /// Scratch G, f_free and a zero q̇ for measures computed without the dynamics.
    g: Vec<f64>,
    f: Vec<f64>,
    qd_zero: Vec<f64>,
    /// The elastic twists: (measure index, index of its reference twist; torso joints
    /// first, the head-torso twist last).
    elastic_twists: Vec<(usize, usize)>,
    /// Evaluations that fell back to the guarded hand-written code (a singular point).
    pub fallbacks: u64,
}

impl Generated {
    pub(super) fn new(k: &dyn Kernel, names: &[String]) -> Self {
        // The `_el` measures in order: torso joints 1.., then the head-torso twist,
        // as `ElasticReference::twist` then `twist_head`.
        let elastic_twists = names
            .iter()
            .enumerate()
            .filter(|(_, n)| n.ends_with("_el"))
            .enumerate()
            .map(|(t, (m, _))| (m, t))
            .collect();
        Generated {
            r0: vec![0.0; k.layout().elastic_reference_len],
            radius: vec![0.0; names.len()],
            g: vec![0.0; k.layout().mass_matrix_len],
            f: vec![0.0; k.layout().nq()],
            qd_zero: vec![0.0; k.layout().nq()],
            elastic_twists,
            fallbacks: 0,
        }
    }

    /// The flat elastic reference the kernel takes.
    fn fill_reference(&mut self, r0: &ElasticReference) {
        let mut i = 0;
        for c in r0.c.iter().chain([&r0.neck, &r0.neck_head]) {
            self.r0[i..i + 3].copy_from_slice(c);
            i += 3;
        }
    }

    /// Elastic twists from the relative twists the kernel wrote: minus the reference
    /// twist, wrapped into (−π, π].
    fn wrap_elastic_twists(&self, r0: &ElasticReference, values: &mut [f64]) {
        for &(m, t) in &self.elastic_twists {
            let twist0 = r0.twist.get(t).copied().unwrap_or(r0.twist_head);
            values[m] = wrap(values[m] - twist0);
        }
    }
}

impl MeasureSet {
    /// The measures' values alone at `q` (the kernel's generated `measure_values`), for
    /// event functions: the gradients and singular flags keep their last values.
    pub fn compute_values(
        &mut self,
        k: &dyn Kernel,
        q: &[f64],
        p: &Parameters,
        r0: &ElasticReference,
    ) {
        let gen_ = &mut self.generated;
        gen_.fill_reference(r0);
        k.measure_values(q, p, &gen_.r0, &mut self.v, &mut self.values);
        gen_.wrap_elastic_twists(r0, &mut self.values);
    }

    /// The generated measures without the dynamics (G and f_free go to scratch, off
    /// the hot path); `false` (nothing usable written) if some measure is at a
    /// singular point of its gradient.
    pub(super) fn compute_generated(
        &mut self,
        k: &dyn Kernel,
        (q, p): (&[f64], &Parameters),
        r0: &ElasticReference,
    ) -> bool {
        // Taken out and put back (moving a Vec allocates nothing).
        let gen_ = &mut self.generated;
        let (qd, mut g, mut f) = (
            std::mem::take(&mut gen_.qd_zero),
            std::mem::take(&mut gen_.g),
            std::mem::take(&mut gen_.f),
        );
        let accepted = self.generated_pass(k, (q, &qd), p, r0, (&mut g, &mut f));
        let gen_ = &mut self.generated;
        (gen_.qd_zero, gen_.g, gen_.f) = (qd, g, f);
        accepted
    }

    /// G (packed upper) into `g`, f_free into `f` and the generated measures, in one
    /// pass of the kernel; `false` (the measures unusable) if some measure is at a
    /// singular point of its gradient.
    pub(super) fn generated_pass(
        &mut self,
        k: &dyn Kernel,
        (q, qdot): (&[f64], &[f64]),
        p: &Parameters,
        r0: &ElasticReference,
        (g, f): (&mut [f64], &mut [f64]),
    ) -> bool {
        let gen_ = &mut self.generated;
        gen_.fill_reference(r0);
        k.dynamics_measures(
            q,
            qdot,
            p,
            &gen_.r0,
            g,
            f,
            MeasureOutputs {
                joint_vectors: &mut self.v,
                values: &mut self.values,
                gradients: &mut self.grad,
                radii: &mut gen_.radius,
                solve_blocks: &mut self.solve_blocks,
            },
        );
        self.accept_generated(r0)
    }

    /// Finish the generated outputs (written into `values` and `grad`) unless some
    /// measure is at a singular point of its gradient: then `false`, and the caller
    /// overwrites them with the guarded path.
    fn accept_generated(&mut self, r0: &ElasticReference) -> bool {
        let gen_ = &mut self.generated;
        if gen_
            .radius
            .iter()
            .any(|&r| r <= SINGULAR_RADIUS2 || r.is_nan())
        {
            gen_.fallbacks += 1;
            return false;
        }
        gen_.wrap_elastic_twists(r0, &mut self.values);
        self.singular.fill(false);
        true
    }
}

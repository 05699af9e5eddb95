//! Flying from one layout into the next after a change in flight: where each vehicle's
//! command starts from, how long the blend lasts, and the rigid turn of those flying on.

use super::layout::{Layout, LayoutInputs, blend};
use super::turn::TurnBlend;
use super::{Quintic, Reference, VehicleFix};
use nalgebra::Vector3;

/// The fastest a parked vehicle is asked to fly while it rejoins the formation, m/s.
const CATCH_UP_SPEED: f64 = 6.0;
/// The largest acceleration, relative to the formation, a transition asks of a vehicle, m/s².
/// Measured on `reconfigure`: at 1.5 and 2.8 m/s² the default tuning's slow translation loop
/// fell metres behind and vehicles tumbled; at 1 m/s² they keep up.
const CATCH_UP_ACCEL: f64 = 4.0;

/// Where a vehicle's command starts a transition from.
#[derive(Debug, Clone, Copy)]
pub(super) enum Origin {
    /// Its command at the change, carried along with the path from then on: it depends on
    /// no measurement, so it cannot jump while the neighbours it used to follow move away.
    /// If the change interrupted another transition, that transition's command instead.
    Moving(Vector3<f64>),
    /// A fixed point (a vehicle that is parked).
    Fixed(Vector3<f64>),
}

impl Origin {
    /// The reference the transition starts from, with the path at `path` now.
    fn reference(&self, path: &Reference) -> Reference {
        match *self {
            Origin::Moving(offset) => Reference {
                position: path.position + offset,
                ..*path
            },
            Origin::Fixed(p) => Reference::hold(p),
        }
    }
}

/// A change being flown: the new layout is blended in over `duration` from `origins`; the
/// vehicles that fly on through it (those with a moving origin) turn as one body about
/// `pivot`, the new layout's leader, by `turn`.
#[derive(Debug, Clone)]
pub(super) struct Transition {
    start: f64,
    duration: f64,
    origins: Vec<Origin>,
    pivot: Option<usize>,
    turn: TurnBlend,
    /// The transition this change cut short, still flown underneath as the moving origins,
    /// so a command's velocity does not jump when changes come quickly.
    interrupted: Option<Box<Interrupted>>,
}

/// A transition cut short by a later change, with the layout it was flying into.
#[derive(Debug, Clone)]
struct Interrupted {
    layout: Layout,
    transition: Option<Transition>,
    commands: Vec<Reference>,
}

/// What flying a stage needs besides the layout and its transition.
pub(super) struct StageInputs<'a> {
    /// The layout inputs (`follow_neighbours` is turned off under a transition).
    pub layout: LayoutInputs<'a>,
    /// Where each vehicle that left the formation holds.
    pub parked: &'a [Option<Vector3<f64>>],
}

impl Transition {
    /// Plans the transition of a change at `t`: `current` holds everyone's command just
    /// before it, `target` the new layout's, `pivot` the new leader if it flies on.
    /// `interrupted`, if a transition was under way, is it with the layout it flew into and
    /// that layout's commands now: the turn is then fitted from those (the interrupted
    /// transition, still flown underneath, does its own turning).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn plan(
        t: f64,
        origins: Vec<Origin>,
        pivot: Option<usize>,
        current: &[Reference],
        target: &[Reference],
        path_speed: f64,
        shortest: f64,
        interrupted: Option<(Layout, Transition, Vec<Reference>)>,
    ) -> Transition {
        let fit_from = interrupted.as_ref().map_or(current, |(_, _, c)| &c[..]);
        let flying_on = |v: usize| matches!(origins[v], Origin::Moving(_)) && Some(v) != pivot;
        let turn = match pivot {
            Some(p) => {
                let (from, to): (Vec<_>, Vec<_>) = (0..origins.len())
                    .filter(|&v| flying_on(v))
                    .map(|v| {
                        (
                            fit_from[v].position - fit_from[p].position,
                            target[v].position - target[p].position,
                        )
                    })
                    .unzip();
                TurnBlend::fit(&from, &to)
            }
            None => TurnBlend::none(),
        };
        // A vehicle far from its new slot gets longer. Over a quintic of duration T a move
        // of D peaks at 1.875·D/T in speed and 5.77·D/T² in acceleration: keep the
        // acceleration relative to the formation under CATCH_UP_ACCEL. A turn of θ at
        // radius r adds θ·r to the way and peaks at (1.875·θ/T)²·r in centripetal
        // acceleration. A parked vehicle also has to catch up with the formation moving on
        // at V, so its whole command speed, about 1.875·(D + V·T)/T, is kept under
        // CATCH_UP_SPEED.
        let margin = (CATCH_UP_SPEED - 1.875 * path_speed).max(0.5);
        let mut duration = shortest;
        for (v, ((a, b), origin)) in target.iter().zip(current).zip(&origins).enumerate() {
            let mut gap = (a.position - b.position).norm();
            if let Some(p) = pivot.filter(|_| flying_on(v)) {
                let radius = (b.position - current[p].position).norm();
                gap += turn.angle() * radius;
                duration = duration.max(1.875 * turn.angle() * (radius / CATCH_UP_ACCEL).sqrt());
            }
            duration = duration.max((5.77 * gap / CATCH_UP_ACCEL).sqrt());
            if let Origin::Fixed(_) = origin {
                duration = duration.max(1.875 * gap / margin);
            }
        }
        Transition {
            start: t,
            duration,
            origins,
            pivot,
            turn,
            interrupted: interrupted.map(|(layout, transition, commands)| {
                Box::new(Interrupted {
                    layout,
                    transition: Some(transition),
                    commands,
                })
            }),
        }
    }

    /// Whether the blend is complete at `t`.
    pub(super) fn done(&self, t: f64) -> bool {
        t - self.start >= self.duration
    }
}

/// Every vehicle's command from `layout`, blended in from `transition`'s origins if one is
/// under way; without the repulsion layer. Vehicles outside the layout hold where they
/// are parked (or, never parked, where they are).
pub(super) fn fly(
    layout: &Layout,
    transition: Option<&mut Transition>,
    inp: &StageInputs,
    out: &mut Vec<Reference>,
) {
    let t = inp.layout.t;
    out.clear();
    out.extend(
        inp.layout
            .fixes
            .iter()
            .enumerate()
            .map(|(v, f): (usize, &VehicleFix)| {
                Reference::hold(inp.parked.get(v).copied().flatten().unwrap_or(f.position))
            }),
    );
    let Some(tr) = transition else {
        layout.commands(&inp.layout, out);
        return;
    };
    let s = Quintic::at(t - tr.start, tr.duration);
    // On the way, a neighbour is nowhere near the slot the new layout gives it: the
    // Anti-Collision slots are flown from the neighbours' slots until the blend is complete.
    let layout_inputs = LayoutInputs {
        follow_neighbours: false,
        ..inp.layout
    };
    layout.commands(&layout_inputs, out);
    let under = match tr.interrupted.as_deref_mut() {
        Some(below) => {
            let below_tr = below.transition.as_mut().filter(|b| !b.done(t));
            let finished = below_tr.is_none();
            fly(&below.layout, below_tr, inp, &mut below.commands);
            if finished {
                below.transition = None;
            }
            Some(&below.commands[..])
        }
        None => None,
    };
    let path = inp.layout.path.sample(t);
    let from_of = |v: usize, origin: Origin| match (origin, under.and_then(|u| u.get(v))) {
        (Origin::Moving(_), Some(under)) => *under,
        (origin, _) => origin.reference(&path),
    };
    let turn = tr
        .pivot
        .and_then(|p| Some(tr.turn.at(s, &from_of(p, *tr.origins.get(p)?), out.get(p)?)));
    // A vehicle beyond those the change knew of would fly its layout's command unblended.
    for (v, (o, &origin)) in out.iter_mut().zip(&tr.origins).enumerate() {
        let from = from_of(v, origin);
        *o = match (origin, &turn) {
            (Origin::Moving(_), Some(turn)) => turn.blend(&from, o),
            _ => blend(&from, o, s),
        };
    }
}

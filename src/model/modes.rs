//! The modes as a Model Exchange importer sees them (docs/model-exchange.md): the mode is the
//! discrete state, the derivatives are those of the current mode ([`Model::rhs`]), and a fixed
//! vector of event indicators marks every switch by a sign change:
//!
//! | slot | guards | while the mode holds |
//! |---|---|---|
//! | 0 | the −b side: δ + b (free flight), −(δ + b) (−b contact) | > 0 |
//! | 1 | the +b side: b − δ (free flight), δ − b (+b contact) | > 0 |
//! | 2 | the rotor: its speed along its sliding direction, or the forward break-away margin while stuck | > 0 |
//! | 3 | the rotor's backward break-away margin while stuck | > 0 |
//! | 4, 5 | the flywheel, as 2 and 3 | > 0 |
//!
//! Each is the engine's event function of the current mode ([`Model::event_set`], ≥ 0 while the
//! mode holds), divided by its scale (b, Ω0, Tr) and raised by [`HYSTERESIS`]; a slot the mode has
//! no function for holds 1. The indicator crosses zero a little past the boundary, where the
//! event function is −[`HYSTERESIS`]; [`Model::due_switch`] switches wherever the event function
//! is below zero. So a root the importer locates on either side of the indicator's zero (within
//! the hysteresis) is switched, and the new mode's indicators start at or above the hysteresis:
//! the importer cannot find the same root again and stall.

use super::{ClearanceModel, EventFn, EventKind, Inputs, Mode, Model, State};

/// The number of event indicators.
pub const INDICATORS: usize = 6;

/// How far past its boundary (relative to its scale) an event function goes before its
/// indicator changes sign. Far below any tolerance an importer integrates with (a contact
/// switch comes 7e-12 rad late), far above the rounding of a located root.
pub const HYSTERESIS: f64 = 1e-9;

/// The indicator of a slot the current mode has no event function for.
const INACTIVE: f64 = 1.0;

/// The slot of an event function of `mode`.
fn slot(kind: EventKind, mode: &Mode) -> usize {
    match kind {
        EventKind::EnterNegativeContact => 0,
        EventKind::EnterPositiveContact => 1,
        EventKind::LeaveContact if mode.contact < 0 => 0,
        EventKind::LeaveContact => 1,
        EventKind::RotorStops | EventKind::RotorBreaksAway(true) => 2,
        EventKind::RotorBreaksAway(false) => 3,
        EventKind::FlywheelStops | EventKind::FlywheelBreaksAway(true) => 4,
        EventKind::FlywheelBreaksAway(false) => 5,
    }
}

/// `value` where it is a usable scale, else 1.
fn scale_or_one(value: f64) -> f64 {
    if value.is_finite() && value > 0.0 {
        value
    } else {
        1.0
    }
}

impl Model {
    /// The magnitude an event function of `kind` is measured in: the clearance for contact,
    /// the initial speed for stops, the normalizing torque for break-away.
    fn event_scale(&self, kind: EventKind) -> f64 {
        match kind {
            EventKind::EnterNegativeContact | EventKind::EnterPositiveContact | EventKind::LeaveContact => {
                scale_or_one(self.params.b)
            }
            EventKind::RotorStops | EventKind::FlywheelStops => scale_or_one(self.params.omega0),
            EventKind::RotorBreaksAway(_) | EventKind::FlywheelBreaksAway(_) => scale_or_one(self.derived.tr),
        }
    }

    /// The event indicators of `mode` at state `y` (the table in the module docs).
    pub fn event_indicators(&self, mode: &Mode, inputs: &Inputs, y: &State) -> [f64; INDICATORS] {
        let mut z = [INACTIVE; INDICATORS];
        for f in self.event_set(mode, inputs, y).as_slice() {
            z[slot(f.kind, mode)] = self.event_value(f, mode, inputs, y) / self.event_scale(f.kind) + HYSTERESIS;
        }
        z
    }

    /// The switch due at state `y` in `mode`: the first event function (in the engine's order)
    /// below zero, i.e. the state lies outside the mode's region. `None` while the mode holds.
    pub fn due_switch(&self, mode: &Mode, inputs: &Inputs, y: &State) -> Option<EventKind> {
        let events = self.event_set(mode, inputs, y);
        let below = |f: &&EventFn| self.event_value(f, mode, inputs, y) < 0.0;
        events.as_slice().iter().find(below).map(|f| f.kind)
    }

    /// The switch of `kind` at the importer's state `y`: a contact switch leaves δ where the
    /// importer located it (the hysteresis covers the location error), a stopping body's speed
    /// becomes exactly 0 (a state change the importer must be told of). Returns the new mode.
    pub fn switch_at(&self, mode: &Mode, kind: EventKind, inputs: &Inputs, y: &mut State) -> Mode {
        let mut pinned = *y;
        let next = self.switch(mode, kind, inputs, &mut pinned);
        if !kind.is_contact_switch() {
            *y = pinned;
        }
        next
    }

    /// The nominal magnitudes of the state [θ1, δ, ω1, ω2]: 1 rad, the clearance b (1e-2 rad
    /// without one), 1 rad/s — the scales of the engine's absolute tolerances.
    pub fn state_nominals(&self) -> State {
        let b = if self.params.clearance == ClearanceModel::None { 0.0 } else { self.params.b };
        State::new(1.0, if b > 0.0 { b } else { 1e-2 }, 1.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Motion, Params, DELTA, OMEGA1};

    fn paper() -> (Model, Inputs) {
        let params = Params::paper();
        let inputs = Inputs { p_r: params.p_nom, t_ext: 0.0 };
        (Model::new(params).unwrap(), inputs)
    }

    #[test]
    fn contact_indicators_change_sign_just_past_the_clearance_and_the_switch_clears_them() {
        let (model, inputs) = paper();
        let b = model.params.b;
        let mut y = model.initial_state();
        let mut mode = model.initial_mode(&inputs, &y);
        assert_eq!(mode.contact, 0);
        assert!(model.event_indicators(&mode, &inputs, &y).iter().all(|&z| z > 0.0));
        // Just inside the hysteresis: the indicator is still positive, the switch is due already.
        y[DELTA] = -b * (1.0 + 0.5 * HYSTERESIS);
        assert!(model.event_indicators(&mode, &inputs, &y)[0] > 0.0);
        assert_eq!(model.due_switch(&mode, &inputs, &y), Some(EventKind::EnterNegativeContact));
        y[DELTA] = -b * (1.0 + 2.0 * HYSTERESIS);
        assert!(model.event_indicators(&mode, &inputs, &y)[0] < 0.0);
        let located = y;
        mode = model.switch_at(&mode, EventKind::EnterNegativeContact, &inputs, &mut y);
        assert_eq!((mode.contact, y), (-1, located), "δ stays where the importer located it");
        // In the new mode at the located state: nothing due, every indicator above the hysteresis.
        assert_eq!(model.due_switch(&mode, &inputs, &y), None);
        assert!(model.event_indicators(&mode, &inputs, &y).iter().all(|&z| z >= HYSTERESIS));
    }

    #[test]
    fn a_sliding_rotor_that_stops_is_due_to_stick_and_a_stuck_one_has_two_margins() {
        let (model, inputs) = paper();
        let mut y = model.initial_state();
        let mode = model.initial_mode(&inputs, &y);
        y[OMEGA1] = -1e-3;
        assert_eq!(model.due_switch(&mode, &inputs, &y), Some(EventKind::RotorStops));
        assert!(model.event_indicators(&mode, &inputs, &y)[2] < 0.0);
        let stuck = model.switch_at(&mode, EventKind::RotorStops, &inputs, &mut y);
        assert_eq!((stuck.rotor, y[OMEGA1]), (Motion::Stuck, 0.0));
        let z = model.event_indicators(&stuck, &inputs, &y);
        assert!(z[2] > HYSTERESIS && z[3] > HYSTERESIS, "both break-away margins hold: {z:?}");
    }
}

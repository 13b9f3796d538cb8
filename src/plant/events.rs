//! Timed events in the plant (`[[plant.events]]`): a force pulse at the tip, or the tip payload
//! changing (picked up or dropped) at a time. The controllers are not told: they see only what
//! the sensors then report.
//!
//! Event times are rounded to the physics step: a pulse from `time` for `duration` acts on the
//! physics steps `n` with `round(time / h) ≤ n < round((time + duration) / h)` (`h` the engine
//! step `physics_dt`), so a 20 ms pulse on a 1 ms step is exactly 20 steps of the force. A
//! payload change takes effect before the first physics step at or after `time`.

/// What happens at an event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventKind {
    /// A constant force, N, in the world frame, at the tip frame's origin, for `duration` s.
    Push { force: [f64; 3], duration: f64 },
    /// The tip payload (a point mass at the tip frame, as `plant.payload_kg`) becomes `kg`:
    /// picked up (`kg` > 0) or dropped (0).
    Payload { kg: f64 },
}

/// One timed event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantEvent {
    /// Start, s of simulated time since the reset.
    pub time: f64,
    pub kind: EventKind,
}

/// At most this many events per scenario (a fixed capacity keeps [`super::PlantOptions`]
/// `Copy`).
pub const MAX_EVENTS: usize = 8;

/// The events of a plant, in the order given (`Copy`, fixed capacity [`MAX_EVENTS`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantEvents {
    list: [Option<PlantEvent>; MAX_EVENTS],
    len: usize,
}

impl PlantEvents {
    /// Events from a slice; `Err` with the capacity when there are too many.
    pub fn new(events: &[PlantEvent]) -> Result<Self, usize> {
        if events.len() > MAX_EVENTS {
            return Err(MAX_EVENTS);
        }
        let mut e = PlantEvents::default();
        for ev in events {
            e.list[e.len] = Some(*ev);
            e.len += 1;
        }
        Ok(e)
    }

    /// Whether there are no events.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many events there are.
    pub fn len(&self) -> usize {
        self.len
    }

    /// The events, in the order given.
    pub fn iter(&self) -> impl Iterator<Item = &PlantEvent> {
        self.list[..self.len].iter().flatten()
    }

    /// The first and one-past-last physics step of event `e` at engine step `h`
    /// (a payload change: `(start, start)`).
    pub fn steps(e: &PlantEvent, h: f64) -> (u64, u64) {
        let start = (e.time / h).round() as u64;
        match e.kind {
            EventKind::Push { duration, .. } => (start, ((e.time + duration) / h).round() as u64),
            EventKind::Payload { .. } => (start, start),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pulse_covers_whole_steps() {
        let e = PlantEvent {
            time: 0.477,
            kind: EventKind::Push {
                force: [5.0, 0.0, 0.0],
                duration: 0.02,
            },
        };
        assert_eq!(PlantEvents::steps(&e, 1e-3), (477, 497));
        assert_eq!(PlantEvents::steps(&e, 0.5e-3), (954, 994));
        assert!(PlantEvents::new(&[e; MAX_EVENTS + 1]).is_err());
        assert_eq!(PlantEvents::new(&[e; 3]).unwrap().iter().count(), 3);
    }
}

//! The controller's outgoing messages: a fixed ring, so nothing allocates.

use pamkit_wire::Message;

/// Ring capacity, messages.
pub const CAPACITY: usize = 64;
/// Slots kept free for replies, valve switches and faults: samples are dropped before these
/// fill (a run's end vents up to eight valves, each reported, then says Done).
pub const RESERVED: usize = 24;

/// A first-in first-out queue of messages.
pub struct Outbox {
    ring: [Message; CAPACITY],
    head: usize,
    len: usize,
}

impl Default for Outbox {
    fn default() -> Self {
        Self::new()
    }
}

impl Outbox {
    /// An empty queue.
    pub const fn new() -> Self {
        Outbox {
            ring: [Message::Heartbeat; CAPACITY],
            head: 0,
            len: 0,
        }
    }

    /// Messages waiting.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing waits.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Queue a reply or a fault; false only if even the reserved slots are full.
    pub fn push(&mut self, m: Message) -> bool {
        if self.len == CAPACITY {
            return false;
        }
        match self.ring.get_mut((self.head + self.len) % CAPACITY) {
            Some(slot) => *slot = m,
            None => return false,
        }
        self.len += 1;
        true
    }

    /// Queue a sample unless that would eat into the reserved slots; false means dropped.
    pub fn push_sample(&mut self, m: Message) -> bool {
        self.len + RESERVED < CAPACITY && self.push(m)
    }

    /// The message queued at position `index` (0 = oldest), e.g. the first one queued after
    /// the queue held `index` messages.
    pub fn first_since(&self, index: usize) -> Option<Message> {
        if index >= self.len {
            return None;
        }
        self.ring.get((self.head + index) % CAPACITY).copied()
    }

    /// The oldest message.
    pub fn pop(&mut self) -> Option<Message> {
        if self.len == 0 {
            return None;
        }
        let m = *self.ring.get(self.head)?;
        self.head = (self.head + 1) % CAPACITY;
        self.len -= 1;
        Some(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_stop_short_of_the_reserved_slots_replies_do_not() {
        let mut o = Outbox::new();
        let mut queued = 0;
        while o.push_sample(Message::Ack { seq: queued }) {
            queued += 1;
        }
        assert_eq!(queued as usize, CAPACITY - RESERVED);
        for _ in 0..RESERVED {
            assert!(o.push(Message::Abort));
        }
        assert!(!o.push(Message::Abort));
        for i in 0..queued {
            assert_eq!(o.pop(), Some(Message::Ack { seq: i }), "first in, first out");
        }
        assert_eq!(o.len(), RESERVED);
    }
}

//! How the crew's threads ([`super::stepping`]) share out a step's chunks without a lock:
//! one atomic word per group of chunks ([`Claim`]), which its owner claims from the front
//! and the other threads from the back; each word, like the crew's other shared counters,
//! alone in its cache line ([`Line`]).
//!
//! Both exist for the cores' caches, not for correctness: the claim counters of two groups
//! sharing a line moved it between the cores at every claim, and a thread claiming another
//! group's chunks from the front moved those vehicles' state between the cores twice a
//! step. Apart from the crew so the word's bit layout and its test read on their own.

/// A value alone in its cache line (and the next, which x86 prefetches in pairs), so the
/// threads writing one of the crew's counters do not take the line of another from each
/// other: the claim counters of the two groups shared a line, which then moved between
/// the cores at every claim.
#[repr(align(128))]
pub(super) struct Line<X>(pub(super) X);

impl<X> std::ops::Deref for Line<X> {
    type Target = X;
    fn deref(&self) -> &X {
        &self.0
    }
}

/// A group's claim word: the step's tag (its number, modulo 2²⁴) in the top 24 bits, then
/// the chunks claimed from the front (by the group's owner, in order) and from the back (by
/// the others, from the last one down), 20 bits each.
///
/// A thread that runs out of its own chunks takes the other group's last ones, which its
/// owner would reach last: from step to step the same few chunks are taken, so their
/// vehicles' state stays in the taker's cache. Taken from the front, the next unclaimed
/// chunk, they were flown by the owner one step and by the other thread the next, and
/// their state (≈ 2.5 kB per vehicle) moved between the cores twice a step.
pub(super) struct Claim;

impl Claim {
    const SIDE_BITS: u32 = 20;
    const SIDE: u64 = (1 << Self::SIDE_BITS) - 1;
    const TAG_SHIFT: u32 = 2 * Self::SIDE_BITS;
    /// Most chunks a crew makes (the claim's sides count up to this).
    pub(super) const MAX_CHUNKS: usize = Self::SIDE as usize;

    /// The word at the start of step `number`: nothing claimed.
    pub(super) fn start(number: u64) -> u64 {
        Self::tag(number) << Self::TAG_SHIFT
    }

    fn tag(number: u64) -> u64 {
        number & ((1 << (64 - Self::TAG_SHIFT)) - 1)
    }

    /// From word `v` of group `start..end` in step `number`: the next word and the chunk it
    /// claims, from the front if `owner`, else from the back; none if the word is of
    /// another step or every chunk is claimed.
    pub(super) fn next(
        v: u64,
        number: u64,
        start: usize,
        end: usize,
        owner: bool,
    ) -> Option<(u64, usize)> {
        let (front, back) = ((v >> Self::SIDE_BITS) & Self::SIDE, v & Self::SIDE);
        if v >> Self::TAG_SHIFT != Self::tag(number) || (front + back) as usize >= end - start {
            return None;
        }
        Some(if owner {
            (v + (1 << Self::SIDE_BITS), start + front as usize)
        } else {
            (v + 1, end - 1 - back as usize)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The owner's claims from the front and the others' from the back meet without
    /// overlap: every chunk of the group once, and nothing from a word of another step.
    #[test]
    fn front_and_back_claims_take_every_chunk_once() {
        let (start, end, number) = (8, 15, (1 << 24) + 3);
        let mut v = Claim::start(number);
        let mut taken = Vec::new();
        for k in 0.. {
            let Some((next, chunk)) = Claim::next(v, number, start, end, k % 3 == 0) else {
                break;
            };
            taken.push(chunk);
            v = next;
        }
        taken.sort_unstable();
        assert_eq!(taken, (start..end).collect::<Vec<_>>());
        assert_eq!(
            Claim::next(Claim::start(number), number + 1, start, end, true),
            None
        );
        assert_eq!(
            Claim::next(Claim::start(number), number, start, end, false),
            Some((Claim::start(number) + 1, end - 1))
        );
    }
}

//! A reader's promise on hostile bytes: any input gives a result or an error, never a panic.
//!
//! The readers' property tests share this driver: real files mutated at random (bytes replaced,
//! inserted, removed, the file cut short), and random bytes with and without a valid header.

use proptest::prelude::*;

/// One random edit: a position, a byte and the kind of edit.
pub type Edit = (usize, u8, u8);

/// `seed` with `edits` applied. When `structure` is not empty, a fifth kind of edit writes one
/// of those bytes (the separators and signs the reader's grammar turns on).
pub fn mutate(seed: &[u8], edits: &[Edit], structure: &[u8]) -> Vec<u8> {
    let kinds = if structure.is_empty() { 4 } else { 5 };
    let mut b = seed.to_vec();
    for &(pos, byte, op) in edits {
        if b.is_empty() {
            b.push(byte);
            continue;
        }
        let p = pos % b.len();
        match op % kinds {
            0 => b[p] = byte,
            1 => b.insert(p, byte),
            2 => {
                b.remove(p);
            }
            3 if kinds == 5 => b[p] = structure[byte as usize % structure.len()],
            _ => b.truncate(p),
        }
    }
    b
}

/// Runs `no_panic` on `cases` mutations of the seeds, then on `cases` random byte strings, each
/// alone and after `head`.
pub fn never_panics(
    seeds: &[Vec<u8>],
    structure: &[u8],
    head: &[u8],
    cases: u32,
    no_panic: impl Fn(&[u8]),
) {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    runner
        .run(
            &(
                0..seeds.len(),
                proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8),
            ),
            |(k, edits)| {
                no_panic(&mutate(&seeds[k], &edits, structure));
                Ok(())
            },
        )
        .unwrap();
    runner
        .run(&proptest::collection::vec(any::<u8>(), 0..400), |b| {
            no_panic(&b);
            let mut with_head = head.to_vec();
            with_head.extend_from_slice(&b);
            no_panic(&with_head);
            Ok(())
        })
        .unwrap();
}

//! The wavefront's shading order: live paths grouped by what their ray found, by a stable
//! counting sort, so one model's points are shaded one after another.

/// Counting-sort buckets for one wave, reused from bounce to bounce: bucket 0 holds the
/// misses (the environment or the background), bucket 1 + m the hits on material m, and
/// the last bucket hits without a material (area lights' analytic shapes, bare emitters).
pub(crate) struct MaterialBins {
    counts: Vec<u32>,
    keys: Vec<u32>,
    order: Vec<u32>,
}

impl MaterialBins {
    /// Buckets for a scene of `materials` materials.
    pub fn new(materials: usize) -> MaterialBins {
        MaterialBins {
            counts: vec![0; materials + 2],
            keys: Vec::new(),
            order: Vec::new(),
        }
    }

    /// `items` reordered by bucket, keeping their order within a bucket. `hit_material(i)`
    /// is None for a miss, Some(None) for a hit without a material, Some(Some(m)) for a hit
    /// on material m (an index out of range counts as no material).
    pub fn sort(
        &mut self,
        items: &[u32],
        mut hit_material: impl FnMut(u32) -> Option<Option<usize>>,
    ) -> &[u32] {
        let buckets = self.counts.len();
        let none = (buckets - 1) as u32;
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.keys.clear();
        for &i in items {
            let key = match hit_material(i) {
                None => 0,
                Some(Some(m)) if m + 2 < buckets => m as u32 + 1,
                Some(_) => none,
            };
            self.counts[key as usize] += 1;
            self.keys.push(key);
        }
        // Exclusive prefix sums: each bucket's first slot.
        let mut next = 0;
        for c in self.counts.iter_mut() {
            let n = *c;
            *c = next;
            next += n;
        }
        self.order.clear();
        self.order.resize(items.len(), 0);
        for (&i, &key) in items.iter().zip(&self.keys) {
            let slot = &mut self.counts[key as usize];
            self.order[*slot as usize] = i;
            *slot += 1;
        }
        &self.order
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_group_by_material_and_keep_order_within_a_bin() {
        let mut bins = MaterialBins::new(3);
        // Item -> what it hit: misses, materials 2 and 0, a bare emitter, a bad index.
        let hit = |i: u32| match i % 5 {
            0 => Some(Some(2)),
            1 => None,
            2 => Some(Some(0)),
            3 => Some(None),
            _ => Some(Some(7)),
        };
        let items: Vec<u32> = (0..12).rev().collect();
        let order = bins.sort(&items, hit).to_vec();
        assert_eq!(order, vec![11, 6, 1, 7, 2, 10, 5, 0, 9, 8, 4, 3]);
        // Reused: a second sort starts from empty buckets.
        let order = bins.sort(&[3, 1], hit).to_vec();
        assert_eq!(order, vec![1, 3]);
        assert!(bins.sort(&[], hit).is_empty());
    }
}

//! Mesh topology: merging equal vertices, the edge census behind the defect report, boundary loops.

use serde::Serialize;

use crate::math::{Real, Vec3};

/// What is wrong with a mesh, with counts (issue 11, item 2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Defects {
    /// Triangles of (near) zero area.
    pub degenerate_triangles: usize,
    /// Edges with exactly one triangle.
    pub boundary_edges: usize,
    /// Edges shared by three or more triangles.
    pub non_manifold_edges: usize,
    /// Edges shared by two triangles that traverse it in the same direction (their normals disagree).
    pub inconsistent_edges: usize,
    /// Closed chains of boundary edges (holes and outer rims).
    pub boundary_loops: usize,
    /// No boundary and no non-manifold edge.
    pub closed: bool,
    /// The enclosed volume by the divergence theorem, for a closed mesh [m³] (positive when the
    /// normals face outward).
    pub signed_volume_m3: Option<Real>,
    /// Whether the normals face outward consistently: for a closed mesh, consistent edges and a
    /// positive volume; for an open one, consistent edges (the side is the file's choice).
    pub outward_consistent: bool,
    /// The boundary loops as vertex sequences (surface on the left, seen from the normal side).
    #[serde(skip)]
    pub loops: Vec<Vec<u32>>,
}

/// Merges vertices with bitwise-equal coordinates (`-0.0` taken as `0.0`); returns the distinct
/// vertices in first-seen order and the old-to-new index map (see [`VertexMerger`]).
pub(crate) fn merge_vertices(vertices: &[[Real; 3]]) -> (Vec<[Real; 3]>, Vec<u32>) {
    let mut merger = VertexMerger::with_capacity(vertices.len());
    let remap = vertices.iter().map(|v| merger.insert(v)).collect();
    (merger.finish(), remap)
}

/// Merges vertices with bitwise-equal coordinates as they arrive (`-0.0` taken as `0.0`), so that a
/// reader can index triangle corners without first storing every corner. Open addressing on the
/// bit patterns: a binary STL of 1e6 triangles has 3e6 corners, and a general-purpose map would
/// dominate the load.
pub(crate) struct VertexMerger {
    /// A slot holds the vertex index (low half) and 32 bits of its hash (high half), so probing
    /// past other vertices does not read them; `u64::MAX` is empty.
    slots: Vec<u64>,
    unique: Vec<[Real; 3]>,
}

impl VertexMerger {
    /// A merger sized for about `corners` insertions.
    pub(crate) fn with_capacity(corners: usize) -> VertexMerger {
        // Most meshes share each vertex among about six triangles: size the table for a sixth of
        // the corners and grow it at half load, so that it stays small enough for the caches.
        let cap = (corners / 3).next_power_of_two().max(1024);
        VertexMerger {
            slots: vec![u64::MAX; cap],
            unique: Vec::with_capacity(corners / 5 + 16),
        }
    }

    #[inline(always)]
    fn bits(v: &[Real; 3]) -> [u64; 3] {
        v.map(|x| (x + 0.0).to_bits())
    }

    /// Coordinates read from f32 files have 29 zero low bits: mix every input bit into the low bits
    /// the table uses (multiply-xorshift rounds as in MurmurHash3's finaliser).
    #[inline(always)]
    fn hash(b: &[u64; 3]) -> u64 {
        let mut h = (b[0] ^ b[1].rotate_left(21)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        h = (h ^ b[2].rotate_left(42) ^ (h >> 31)).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        h ^= h >> 32;
        h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h ^ (h >> 29)
    }

    /// The index of `v` among the distinct vertices, a new one if it has not been seen.
    #[inline]
    pub(crate) fn insert(&mut self, v: &[Real; 3]) -> u32 {
        let b = Self::bits(v);
        let h = Self::hash(&b);
        let tag = h >> 32;
        let mask = self.slots.len() - 1;
        let mut i = (h as usize) & mask;
        let index = loop {
            let slot = self.slots[i];
            if slot == u64::MAX {
                let k = self.unique.len();
                self.slots[i] = (tag << 32) | k as u64;
                self.unique.push([v[0] + 0.0, v[1] + 0.0, v[2] + 0.0]);
                break k as u32;
            }
            let s = slot as u32;
            if slot >> 32 == tag && Self::bits(&self.unique[s as usize]) == b {
                return s;
            }
            i = (i + 1) & mask;
        };
        if 2 * self.unique.len() > self.slots.len() {
            self.grow();
        }
        index
    }

    /// Doubles the table and re-inserts every distinct vertex.
    fn grow(&mut self) {
        let cap = 2 * self.slots.len();
        self.slots.clear();
        self.slots.resize(cap, u64::MAX);
        for (k, u) in self.unique.iter().enumerate() {
            let h = Self::hash(&Self::bits(u));
            let mut i = (h as usize) & (cap - 1);
            while self.slots[i] != u64::MAX {
                i = (i + 1) & (cap - 1);
            }
            self.slots[i] = ((h >> 32) << 32) | k as u64;
        }
    }

    /// The distinct vertices in first-seen order.
    pub(crate) fn finish(self) -> Vec<[Real; 3]> {
        self.unique
    }
}

/// The defect report: an edge census by sorting the half-edges on their undirected key.
pub(crate) fn defects(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
    face_normals: &[Vec3],
    degenerate: usize,
) -> Defects {
    let half = half_edges(triangles);
    let (mut boundary, mut non_manifold, mut inconsistent) = (0, 0, 0);
    let mut boundary_half: Vec<(u32, u32)> = Vec::new();
    let mut i = 0;
    while i < half.len() {
        let mut j = i + 1;
        while j < half.len() && half[j].0 == half[i].0 {
            j += 1;
        }
        match j - i {
            1 => {
                boundary += 1;
                let (lo, hi) = ((half[i].0 >> 32) as u32, half[i].0 as u32);
                boundary_half.push(if half[i].1 & 1 == 1 {
                    (lo, hi)
                } else {
                    (hi, lo)
                });
            }
            2 => {
                if (half[i].1 & 1) == (half[i + 1].1 & 1) {
                    inconsistent += 1;
                }
            }
            _ => non_manifold += 1,
        }
        i = j;
    }
    let loops = boundary_loops(&mut boundary_half);
    let closed = boundary == 0 && non_manifold == 0;
    let signed_volume = closed.then(|| {
        triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|k| vertices[k as usize]);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum::<Real>()
    });
    let _ = face_normals;
    Defects {
        degenerate_triangles: degenerate,
        boundary_edges: boundary,
        non_manifold_edges: non_manifold,
        inconsistent_edges: inconsistent,
        boundary_loops: loops.len(),
        closed,
        signed_volume_m3: signed_volume,
        outward_consistent: inconsistent == 0 && signed_volume.is_none_or(|v| v > 0.0),
        loops,
    }
}

/// The half-edges of `triangles` sorted on their undirected key: `(key, triangle << 1 | forward)`,
/// where the key holds the lower vertex index in its high 32 bits and forward says the half-edge
/// runs from the lower index. Edges of a triangle with a repeated vertex are left out.
fn half_edges(triangles: &[[u32; 3]]) -> Vec<(u64, u32)> {
    let mut half: Vec<(u64, u32)> = Vec::with_capacity(3 * triangles.len());
    for (ti, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if a == b {
                continue;
            }
            let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
            half.push((key, ((ti as u32) << 1) | (a < b) as u32));
        }
    }
    half.sort_unstable_by_key(|h| h.0);
    half
}

/// Turns triangles over so that every piece of the mesh is wound coherently (what trimesh's
/// `repair.fix_winding` and MeshLab's "Re-Orient all faces coherently" do): a breadth-first walk
/// over the edges shared by exactly two triangles makes each neighbour traverse the shared edge
/// opposite to the triangle it was reached from. Each connected piece then keeps the side most
/// of its triangles had in the file, and a closed piece (no edge of its own with one triangle or
/// more than two) is turned to enclose a positive volume, its normals facing outward. Edges of three
/// or more triangles join nothing in the walk (their pieces are oriented apart).
///
/// Returns how many triangles were turned over.
///
/// # Errors
/// The triangles `(a, b)` where the walk meets a triangle that needs both sides: the piece is
/// one-sided (a Moebius strip) and no winding is consistent.
pub(crate) fn fix_winding(
    vertices: &[[Real; 3]],
    triangles: &mut [[u32; 3]],
) -> std::result::Result<usize, (usize, usize)> {
    let n = triangles.len();
    let half = half_edges(triangles);
    // Neighbours across manifold edges, as a compressed table: (triangle, must the two differ in
    // turn-over state?) The two differ when they traverse the edge in the same direction.
    let mut degree = vec![0u32; n];
    // Triangles with an edge of one, or of three or more, triangles: their piece is not closed.
    let mut open = vec![false; n];
    let mut pairs = Vec::new();
    let mut i = 0;
    while i < half.len() {
        let mut j = i + 1;
        while j < half.len() && half[j].0 == half[i].0 {
            j += 1;
        }
        if j - i == 2 {
            let (a, b) = (half[i].1, half[i + 1].1);
            let (ta, tb) = ((a >> 1) as usize, (b >> 1) as usize);
            if ta != tb {
                pairs.push((ta, tb, (a & 1) == (b & 1)));
                degree[ta] += 1;
                degree[tb] += 1;
            }
        } else {
            for h in &half[i..j] {
                open[(h.1 >> 1) as usize] = true;
            }
        }
        i = j;
    }
    let mut start = vec![0usize; n + 1];
    for t in 0..n {
        start[t + 1] = start[t] + degree[t] as usize;
    }
    let mut fill = start.clone();
    let mut adjacent = vec![(0u32, false); start[n]];
    for &(a, b, differ) in &pairs {
        adjacent[fill[a]] = (b as u32, differ);
        fill[a] += 1;
        adjacent[fill[b]] = (a as u32, differ);
        fill[b] += 1;
    }
    // State per triangle: 0 unvisited, 1 kept, 2 turned over.
    let mut state = vec![0u8; n];
    let mut piece = Vec::new();
    let mut turned = 0;
    for seed in 0..n {
        if state[seed] != 0 {
            continue;
        }
        piece.clear();
        state[seed] = 1;
        piece.push(seed);
        let mut head = 0;
        while head < piece.len() {
            let t = piece[head];
            head += 1;
            for &(u, differ) in &adjacent[start[t]..start[t + 1]] {
                let u = u as usize;
                let want = if differ { 3 - state[t] } else { state[t] };
                if state[u] == 0 {
                    state[u] = want;
                    piece.push(u);
                } else if state[u] != want {
                    return Err((t, u));
                }
            }
        }
        let flips = piece.iter().filter(|&&t| state[t] == 2).count();
        let mut invert = 2 * flips > piece.len();
        if !piece.iter().any(|&t| open[t]) {
            // Closed: the divergence theorem's volume, with the walk's orientation.
            let volume: Real = piece
                .iter()
                .map(|&t| {
                    let [a, b, c] = triangles[t].map(|k| Vec3::from(vertices[k as usize]));
                    let v = a.dot(&b.cross(&c));
                    if state[t] == 2 { -v } else { v }
                })
                .sum();
            invert = volume < 0.0;
        }
        for &t in &piece {
            if (state[t] == 2) != invert {
                triangles[t].swap(1, 2);
                turned += 1;
            }
        }
    }
    Ok(turned)
}

/// Chains directed boundary edges `(a, b)` into closed loops; chains that do not close (at
/// non-manifold vertices) are kept as they are.
fn boundary_loops(edges: &mut [(u32, u32)]) -> Vec<Vec<u32>> {
    edges.sort_unstable();
    let mut used = vec![false; edges.len()];
    let mut loops = Vec::new();
    for start in 0..edges.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let first = edges[start].0;
        let mut chain = vec![first];
        let mut at = edges[start].1;
        while at != first {
            chain.push(at);
            // The unused edge leaving `at` (edges are sorted by their first vertex).
            let lo = edges.partition_point(|e| e.0 < at);
            let next = (lo..edges.len())
                .take_while(|&k| edges[k].0 == at)
                .find(|&k| !used[k]);
            match next {
                Some(k) => {
                    used[k] = true;
                    at = edges[k].1;
                }
                None => break,
            }
        }
        loops.push(chain);
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_keeps_first_seen_order_and_folds_negative_zero() {
        let v = [
            [0.0, 1.0, 2.0],
            [3.0, 4.0, 5.0],
            [-0.0, 1.0, 2.0],
            [3.0, 4.0, 5.0],
        ];
        let (u, map) = merge_vertices(&v);
        assert_eq!(u.len(), 2);
        assert_eq!(map, vec![0, 1, 0, 1]);
    }

    #[test]
    fn a_square_of_two_triangles_has_one_loop_of_four_edges() {
        let v: Vec<Vec3> = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]]
            .iter()
            .map(|p| Vec3::from(*p))
            .collect();
        let t = [[0, 1, 2], [0, 2, 3]];
        let d = defects(&v, &t, &[], 0);
        assert_eq!(
            (d.boundary_edges, d.boundary_loops, d.inconsistent_edges),
            (4, 1, 0)
        );
        assert_eq!(d.loops[0].len(), 4);
        assert!(!d.closed && d.outward_consistent);
        // One triangle turned over: the shared edge is inconsistent.
        let d = defects(&v, &[[0, 1, 2], [0, 3, 2]], &[], 0);
        assert_eq!(d.inconsistent_edges, 1);
        assert!(!d.outward_consistent);
    }
}

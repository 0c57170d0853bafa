//! T3: vertex caches and the orders that use them (8.5.2, "Pufferbarát háromszögsáv-képző
//! algoritmus" and "Általános renderelési szekvenciák létrehozása").
//!
//! * [`simulate`] / [`simulate_strip`]: a post-transform vertex cache of any size, FIFO (a hit
//!   changes nothing; a miss evicts the oldest entry, the model of most hardware the text
//!   describes) or LRU (a hit moves the vertex to the front). ACMR is misses per triangle,
//!   ATVR misses per referenced vertex (1 is the optimum; ACMR's optimum is about 0.5 for
//!   closed meshes since f ≈ 2v, 8.2).
//! * [`forsyth_order`]: a cache-aware reordering of a triangle list, T. Forsyth, "Linear-Speed
//!   Vertex Cache Optimisation" (2006): each vertex gets a score from its position in a modelled
//!   LRU cache and a boost for few remaining triangles, and the triangle of highest score sum
//!   among those touching the cache is emitted next.
//! * [`buffer_friendly_strip_order`]: the text's order of strips: start with one strip, keep a
//!   software FIFO of the vertices sent, and always send next the strip whose vertices the cache
//!   holds most of (what NVTriStrip does).
//! * [`universal_order`]: the cache-size independent order of the text: the dual graph is cut
//!   into two halves of nearly equal size with few cut edges, each half ordered recursively, the
//!   first half ending and the second starting at the two sides of one cut edge (the text's step
//!   3). The text uses MeTiS for the balanced cut; here it is grown by breadth-first search from
//!   the start triangle and improved by one pass of boundary moves with positive gain
//!   (Fiduccia–Mattheyses style), which is linear per level. Like a space-filling curve
//!   (fig. 8.7), every run of the result is spatially compact, whatever the cache size.

use std::collections::{HashMap, VecDeque};

use super::indexed::edge_key;
use super::strip::{expand_strip, Stripification};

/// Replacement policy of the simulated cache.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CachePolicy {
    /// First in, first out: hits do not reorder.
    Fifo,
    /// Least recently used: a hit moves the vertex to the front.
    Lru,
}

/// Result of a cache simulation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Vertex references that missed (vertices transformed).
    pub misses: usize,
    /// Vertex references in total.
    pub references: usize,
    /// Triangles drawn (zero-area ones of strips excluded).
    pub triangles: usize,
    /// Distinct vertices referenced.
    pub unique_vertices: usize,
}

impl CacheStats {
    /// Average cache miss ratio: misses per triangle.
    pub fn acmr(&self) -> f64 {
        self.misses as f64 / self.triangles.max(1) as f64
    }

    /// Average transform to vertex ratio: misses per distinct vertex (1 is the optimum).
    pub fn atvr(&self) -> f64 {
        self.misses as f64 / self.unique_vertices.max(1) as f64
    }
}

/// A cache of `size` entries over vertex indices.
struct Cache {
    policy: CachePolicy,
    size: usize,
    /// FIFO: the miss counter when the vertex entered; LRU: unused.
    entered: HashMap<u32, usize>,
    misses: usize,
    /// LRU: most recent first.
    lru: VecDeque<u32>,
}

impl Cache {
    fn new(policy: CachePolicy, size: usize) -> Self {
        Cache {
            policy,
            size,
            entered: HashMap::new(),
            misses: 0,
            lru: VecDeque::with_capacity(size + 1),
        }
    }

    /// References `v`; `true` on a miss.
    fn reference(&mut self, v: u32) -> bool {
        if self.size == 0 {
            self.misses += 1;
            return true;
        }
        match self.policy {
            CachePolicy::Fifo => {
                // The cache holds the vertices of the last `size` misses; `at` numbers this
                // vertex's own miss from 0.
                let hit = self
                    .entered
                    .get(&v)
                    .is_some_and(|&at| self.misses - at <= self.size);
                if !hit {
                    self.misses += 1;
                    self.entered.insert(v, self.misses - 1);
                }
                !hit
            }
            CachePolicy::Lru => {
                if let Some(pos) = self.lru.iter().position(|&x| x == v) {
                    self.lru.remove(pos);
                    self.lru.push_front(v);
                    false
                } else {
                    self.misses += 1;
                    self.lru.push_front(v);
                    self.lru.truncate(self.size);
                    true
                }
            }
        }
    }
}

/// Simulates a triangle list (three indices per triangle) through a cache of `size` entries.
pub fn simulate(indices: &[u32], size: usize, policy: CachePolicy) -> CacheStats {
    let mut cache = Cache::new(policy, size);
    let mut seen = std::collections::HashSet::new();
    for &i in indices {
        cache.reference(i);
        seen.insert(i);
    }
    CacheStats {
        misses: cache.misses,
        references: indices.len(),
        triangles: indices.len() / 3,
        unique_vertices: seen.len(),
    }
}

/// Simulates a strip index buffer: every index sent (repeats of swaps and joins included) is a
/// reference; [`super::strip::RESTART`] entries are skipped when `restart` is given. The cache
/// survives a restart, as on hardware.
pub fn simulate_strip(
    indices: &[u32],
    restart: Option<u32>,
    size: usize,
    policy: CachePolicy,
) -> CacheStats {
    let mut cache = Cache::new(policy, size);
    let mut seen = std::collections::HashSet::new();
    let mut references = 0;
    for &i in indices {
        if Some(i) == restart {
            continue;
        }
        references += 1;
        cache.reference(i);
        seen.insert(i);
    }
    CacheStats {
        misses: cache.misses,
        references,
        triangles: expand_strip(indices, restart).len(),
        unique_vertices: seen.len(),
    }
}

/// Cache size Forsyth's scores model (his suggested 32).
pub const FORSYTH_CACHE_SIZE: usize = 32;
const DECAY_POWER: f32 = 1.5;
const LAST_TRI_SCORE: f32 = 0.75;
const VALENCE_BOOST_SCALE: f32 = 2.0;
const VALENCE_BOOST_POWER: f32 = 0.5;

fn forsyth_score(cache_pos: Option<usize>, remaining: u32) -> f32 {
    if remaining == 0 {
        return -1.0;
    }
    let mut score = match cache_pos {
        // The three vertices of the triangle just drawn score a fixed value, so that the next
        // triangle does not just follow the previous one's last edge (a strip), which uses the
        // cache badly.
        Some(p) if p < 3 => LAST_TRI_SCORE,
        Some(p) => {
            let scale = 1.0 / (FORSYTH_CACHE_SIZE - 3) as f32;
            (1.0 - (p - 3) as f32 * scale).powf(DECAY_POWER)
        }
        None => 0.0,
    };
    // Vertices with few triangles left are finished first, so they stop costing cache slots.
    score += VALENCE_BOOST_SCALE * (remaining as f32).powf(-VALENCE_BOOST_POWER);
    score
}

/// Per-vertex lists of the triangles using it (compressed rows).
fn vertex_triangles(triangles: &[[u32; 3]], vertex_count: usize) -> (Vec<usize>, Vec<u32>) {
    let mut start = vec![0usize; vertex_count + 1];
    for t in triangles {
        for &v in t {
            start[v as usize + 1] += 1;
        }
    }
    for i in 0..vertex_count {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![0u32; start[vertex_count]];
    for (i, t) in triangles.iter().enumerate() {
        for &v in t {
            list[fill[v as usize]] = i as u32;
            fill[v as usize] += 1;
        }
    }
    (start, list)
}

/// Forsyth's linear-speed vertex cache optimisation: returns the same triangles (each with its
/// winding) in the new order. Scores model an LRU cache of [`FORSYTH_CACHE_SIZE`] entries; the
/// order also serves other sizes and FIFO caches well (see the tests' figures).
pub fn forsyth_order(triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let vertex_count = triangles
        .iter()
        .flatten()
        .map(|&v| v as usize + 1)
        .max()
        .unwrap_or(0);
    let (start, mut list) = vertex_triangles(triangles, vertex_count);
    let mut remaining: Vec<u32> = (0..vertex_count)
        .map(|v| (start[v + 1] - start[v]) as u32)
        .collect();
    let mut cache_pos: Vec<Option<usize>> = vec![None; vertex_count];
    let mut vscore: Vec<f32> = (0..vertex_count)
        .map(|v| forsyth_score(None, remaining[v]))
        .collect();
    let mut tscore: Vec<f32> = triangles
        .iter()
        .map(|t| t.iter().map(|&v| vscore[v as usize]).sum())
        .collect();
    let mut emitted = vec![false; triangles.len()];
    let mut out = Vec::with_capacity(triangles.len());
    let mut cache: Vec<u32> = Vec::with_capacity(FORSYTH_CACHE_SIZE + 3);
    let mut best = (0..triangles.len()).max_by(|&a, &b| tscore[a].total_cmp(&tscore[b]));
    let mut scan = 0usize;
    while let Some(t) = best {
        emitted[t] = true;
        out.push(triangles[t]);
        // Remove the triangle from its vertices' lists so `remaining` counts the rest.
        for &v in &triangles[t] {
            let v = v as usize;
            let (s, e) = (start[v], start[v] + remaining[v] as usize);
            if let Some(k) = list[s..e].iter().position(|&x| x as usize == t) {
                list.swap(s + k, e - 1);
            }
            remaining[v] -= 1;
        }
        // New LRU cache: the triangle's vertices in front, then the old contents.
        let mut next: Vec<u32> = triangles[t].to_vec();
        next.dedup();
        for &v in &cache {
            if !next.contains(&v) {
                next.push(v);
            }
        }
        for &v in next.iter().skip(FORSYTH_CACHE_SIZE) {
            cache_pos[v as usize] = None;
        }
        next.truncate(FORSYTH_CACHE_SIZE + 3);
        // Vertices beyond the modelled size were pushed out by this triangle.
        let evicted: Vec<u32> = next.iter().skip(FORSYTH_CACHE_SIZE).copied().collect();
        next.truncate(FORSYTH_CACHE_SIZE);
        for (p, &v) in next.iter().enumerate() {
            cache_pos[v as usize] = Some(p);
        }
        best = None;
        let mut best_score = f32::MIN;
        for &v in next.iter().chain(evicted.iter()) {
            let v = v as usize;
            vscore[v] = forsyth_score(cache_pos[v], remaining[v]);
        }
        for &v in next.iter().chain(evicted.iter()) {
            let v = v as usize;
            for &u in &list[start[v]..start[v] + remaining[v] as usize] {
                let u = u as usize;
                let s: f32 = triangles[u].iter().map(|&w| vscore[w as usize]).sum();
                tscore[u] = s;
                if s > best_score {
                    best_score = s;
                    best = Some(u);
                }
            }
        }
        cache = next;
        if best.is_none() {
            // Nothing touches the cache: continue with the next triangle not yet drawn, which
            // keeps the whole algorithm linear.
            while scan < triangles.len() && emitted[scan] {
                scan += 1;
            }
            if scan < triangles.len() {
                best = Some(scan);
            }
        }
    }
    out
}

/// Orders strips as the text's buffer-friendly algorithm does (see the module documentation):
/// returns the strips' indices in sending order. `cache_size` is the FIFO size simulated.
pub fn buffer_friendly_strip_order(strips: &Stripification, cache_size: usize) -> Vec<usize> {
    let n = strips.strips.len();
    let mut vertex_strips: HashMap<u32, Vec<usize>> = HashMap::new();
    for (s, strip) in strips.strips.iter().enumerate() {
        let mut vs = strip.clone();
        vs.sort_unstable();
        vs.dedup();
        for v in vs {
            vertex_strips.entry(v).or_default().push(s);
        }
    }
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    // The FIFO's contents, oldest first.
    let mut fifo: VecDeque<u32> = VecDeque::with_capacity(cache_size + 1);
    let mut next_unsent = 0usize;
    let mut hits = vec![0u32; n];
    let mut candidates: Vec<usize> = Vec::new();
    while order.len() < n {
        // Count, per strip not yet sent, how many of its distinct vertices the cache holds.
        for &c in &candidates {
            hits[c] = 0;
        }
        candidates.clear();
        for &v in &fifo {
            if let Some(list) = vertex_strips.get(&v) {
                for &s in list {
                    if !done[s] {
                        if hits[s] == 0 {
                            candidates.push(s);
                        }
                        hits[s] += 1;
                    }
                }
            }
        }
        let pick = candidates
            .iter()
            .copied()
            .max_by(|&a, &b| hits[a].cmp(&hits[b]).then(b.cmp(&a)));
        let s = match pick {
            Some(s) => s,
            None => {
                while done[next_unsent] {
                    next_unsent += 1;
                }
                next_unsent
            }
        };
        done[s] = true;
        order.push(s);
        for &v in &strips.strips[s] {
            if !fifo.contains(&v) {
                fifo.push_back(v);
                if fifo.len() > cache_size {
                    fifo.pop_front();
                }
            }
        }
    }
    order
}

/// Dual graph: triangles are nodes, edges join triangles sharing an edge (any number of them
/// at a non-manifold edge); compressed rows.
fn dual_graph(triangles: &[[u32; 3]]) -> (Vec<usize>, Vec<u32>) {
    let mut by_edge: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            if a != b {
                by_edge.entry(edge_key(a, b)).or_default().push(t as u32);
            }
        }
    }
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); triangles.len()];
    for faces in by_edge.values() {
        for &a in faces {
            for &b in faces {
                if a != b && !adj[a as usize].contains(&b) {
                    adj[a as usize].push(b);
                }
            }
        }
    }
    let mut start = vec![0usize; triangles.len() + 1];
    for (t, a) in adj.iter().enumerate() {
        start[t + 1] = start[t] + a.len();
    }
    (start, adj.into_iter().flatten().collect())
}

struct Bisector {
    start: Vec<usize>,
    adj: Vec<u32>,
    /// Subset id each triangle currently belongs to.
    set: Vec<u32>,
    next_id: u32,
    order: Vec<u32>,
    /// Scratch: BFS visit stamp.
    seen: Vec<u32>,
    stamp: u32,
}

/// Below this size a subset is ordered by a breadth-first walk instead of cut again.
const LEAF: usize = 4;

impl Bisector {
    fn neighbours(&self, t: u32) -> &[u32] {
        &self.adj[self.start[t as usize]..self.start[t as usize + 1]]
    }

    /// Breadth-first order of `nodes` (all in set `id`) from `from`, jumping to the next
    /// unvisited node when a component is exhausted; stops after `limit` nodes.
    fn bfs(&mut self, nodes: &[u32], id: u32, from: u32, limit: usize) -> Vec<u32> {
        self.stamp += 1;
        let stamp = self.stamp;
        let mut out = Vec::with_capacity(limit);
        let mut queue = VecDeque::new();
        let mut rest = nodes.iter();
        let mut seed = Some(from);
        while out.len() < limit {
            let s = match seed.take() {
                Some(s) => s,
                None => match rest.find(|&&t| self.seen[t as usize] != stamp) {
                    Some(&t) => t,
                    None => break,
                },
            };
            if self.seen[s as usize] == stamp {
                continue;
            }
            self.seen[s as usize] = stamp;
            queue.push_back(s);
            while let Some(t) = queue.pop_front() {
                out.push(t);
                if out.len() == limit {
                    break;
                }
                for k in self.start[t as usize]..self.start[t as usize + 1] {
                    let n = self.adj[k];
                    if self.set[n as usize] == id && self.seen[n as usize] != stamp {
                        self.seen[n as usize] = stamp;
                        queue.push_back(n);
                    }
                }
            }
            queue.clear();
        }
        out
    }

    fn order(&mut self, nodes: Vec<u32>, id: u32, start: u32) {
        if nodes.len() <= LEAF {
            let walk = self.bfs(&nodes, id, start, nodes.len());
            self.order.extend(walk);
            return;
        }
        let half = nodes.len() / 2;
        let first = self.bfs(&nodes, id, start, half);
        let (ida, idb) = (self.next_id, self.next_id + 1);
        self.next_id += 2;
        for &t in &nodes {
            self.set[t as usize] = idb;
        }
        for &t in &first {
            self.set[t as usize] = ida;
        }
        self.refine(&nodes, ida, idb);
        let mut a: Vec<u32> = Vec::with_capacity(half + 1);
        let mut b: Vec<u32> = Vec::with_capacity(nodes.len() - half + 1);
        for &t in &nodes {
            if self.set[t as usize] == ida {
                a.push(t);
            } else {
                b.push(t);
            }
        }
        if a.is_empty() || b.is_empty() {
            let walk = self.bfs(&nodes, id, start, nodes.len());
            self.order.extend(walk);
            return;
        }
        let start_a = if self.set[start as usize] == ida {
            start
        } else {
            a[0]
        };
        // The second half starts across a cut edge from the first half's part far from the
        // start (the last node of the growth that borders it), so the junction is adjacent.
        let mut junction = None;
        for &t in first.iter().rev() {
            if self.set[t as usize] != ida {
                continue;
            }
            if let Some(&n) = self
                .neighbours(t)
                .iter()
                .find(|&&n| self.set[n as usize] == idb)
            {
                junction = Some(n);
                break;
            }
        }
        let start_b = junction.unwrap_or(b[0]);
        self.order(a, ida, start_a);
        self.order(b, idb, start_b);
    }

    /// One pass of single-node moves across the cut with positive gain, keeping the halves
    /// within two nodes of a perfect balance.
    fn refine(&mut self, nodes: &[u32], ida: u32, idb: u32) {
        let mut size_a = nodes
            .iter()
            .filter(|&&t| self.set[t as usize] == ida)
            .count() as i64;
        let total = nodes.len() as i64;
        for &t in nodes {
            let own = self.set[t as usize];
            let (mut same, mut other) = (0i64, 0i64);
            for &n in self.neighbours(t) {
                let s = self.set[n as usize];
                if s == own {
                    same += 1;
                } else if s == ida || s == idb {
                    other += 1;
                }
            }
            if other <= same {
                continue;
            }
            let new_a = if own == ida { size_a - 1 } else { size_a + 1 };
            if (2 * new_a - total).abs() > 4 {
                continue;
            }
            self.set[t as usize] = if own == ida { idb } else { ida };
            size_a = new_a;
        }
    }
}

/// The universal order: triangle indices by recursive bisection of the dual graph (see the
/// module documentation). Starts at a pseudo-peripheral triangle (the last one reached by a
/// breadth-first search from triangle 0) so the first cut runs across the mesh.
pub fn universal_order(triangles: &[[u32; 3]]) -> Vec<u32> {
    let n = triangles.len();
    if n == 0 {
        return Vec::new();
    }
    let (start, adj) = dual_graph(triangles);
    let mut b = Bisector {
        start,
        adj,
        set: vec![0; n],
        next_id: 1,
        order: Vec::with_capacity(n),
        seen: vec![0; n],
        stamp: 0,
    };
    let nodes: Vec<u32> = (0..n as u32).collect();
    let sweep = b.bfs(&nodes, 0, 0, n);
    let far = sweep.last().copied().unwrap_or(0);
    b.order(nodes, 0, far);
    b.order
}

/// Applies a triangle order (as from [`universal_order`]) to a triangle list.
pub fn apply_order(triangles: &[[u32; 3]], order: &[u32]) -> Vec<[u32; 3]> {
    order.iter().map(|&t| triangles[t as usize]).collect()
}

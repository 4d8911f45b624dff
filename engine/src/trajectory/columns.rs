//! Column storage of a [`Trajectory`](super::Trajectory): one column per field of
//! [`Sample`](super::Sample), strings interned per trajectory, decisions in their own table
//! (issue 16). The serde form is the row form, byte for byte: a `Samples` serialises exactly as
//! the `Vec<Sample>` it replaced, a `Decisions` as the `Vec<Decision>`.

use super::factor::{self, FactorValue};
use super::{Decision, Region, Sample};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;
use std::collections::HashMap;
use std::sync::Arc;

/// A column that holds one value until a second, different one arrives (compared by bits for
/// floats), then every value: altitude, a target's speed, the command columns of a target
/// (absent throughout) cost nothing per row.
#[derive(Debug, Clone)]
pub(crate) struct Col<T> {
    /// The value of every row while `values` is empty (None: no real value yet, only fillers).
    first: Option<T>,
    len: usize,
    values: Vec<T>,
}

impl<T> Default for Col<T> {
    fn default() -> Col<T> {
        Col {
            first: None,
            len: 0,
            values: Vec::new(),
        }
    }
}

impl<T: Copy + Eq> Col<T> {
    fn push(&mut self, v: T) {
        if !self.values.is_empty() {
            self.values.push(v);
        } else {
            match self.first {
                None => self.first = Some(v),
                Some(f) if f == v => {}
                Some(f) => {
                    self.values.reserve_exact(self.len + 1);
                    self.values.resize(self.len, f);
                    self.values.push(v);
                }
            }
        }
        self.len += 1;
    }
    /// A row whose value is never read (an absent optional): keeps the column constant.
    fn push_filler(&mut self) {
        if let Some(&v) = self.values.last() {
            self.values.push(v);
        }
        self.len += 1;
    }
    fn get(&self, i: usize) -> T {
        match self.values.get(i) {
            Some(&v) => v,
            None => {
                debug_assert!(i < self.len);
                self.first.expect("a filler row is never read")
            }
        }
    }
    /// Room for `n` more rows, also while the column is constant (then the room is used if it
    /// stops being constant, and given back by `shrink_to_fit` if it never does).
    fn reserve(&mut self, n: usize) {
        // A constant column stores all its rows at once when it stops being constant.
        let more = if self.values.is_empty() {
            self.len + n
        } else {
            n
        };
        self.values.reserve(more);
    }
    fn shrink_to_fit(&mut self) {
        self.values.shrink_to_fit();
    }
    fn heap_bytes(&self) -> usize {
        self.values.capacity() * size_of::<T>()
    }
    fn truncate(&mut self, n: usize) {
        if n < self.len {
            self.len = n;
            self.values.truncate(n);
        }
    }
}

/// An optional float column: presence and value.
#[derive(Debug, Clone, Default)]
pub(crate) struct OptCol {
    present: Col<bool>,
    bits: Col<u64>,
}

impl OptCol {
    fn push(&mut self, v: Option<f64>) {
        self.present.push(v.is_some());
        match v {
            Some(v) => self.bits.push(v.to_bits()),
            None => self.bits.push_filler(),
        }
    }
    fn get(&self, i: usize) -> Option<f64> {
        self.present
            .get(i)
            .then(|| f64::from_bits(self.bits.get(i)))
    }
    fn reserve(&mut self, n: usize) {
        self.present.reserve(n);
        self.bits.reserve(n);
    }
    fn shrink_to_fit(&mut self) {
        self.present.shrink_to_fit();
        self.bits.shrink_to_fit();
    }
    fn heap_bytes(&self) -> usize {
        self.present.heap_bytes() + self.bits.heap_bytes()
    }
    fn truncate(&mut self, n: usize) {
        self.present.truncate(n);
        self.bits.truncate(n);
    }
}

/// A float column that may be constant ([`Col`] over the bits).
#[derive(Debug, Clone, Default)]
pub(crate) struct FloatCol(Col<u64>);

impl FloatCol {
    fn push(&mut self, v: f64) {
        self.0.push(v.to_bits())
    }
    fn get(&self, i: usize) -> f64 {
        f64::from_bits(self.0.get(i))
    }
}

/// Strings interned in first-seen order: id `k` is the `k`-th distinct string pushed, so ids do
/// not depend on the hasher.
///
/// A strategy names its state and factors in the same order at most updates, so each id
/// remembers the id asked right after it last time, and a string equal to that one is found by
/// one comparison, without hashing (issue 16: with 1000 vehicles each one's table is out of the
/// cache by its next update, and the hash lookups were ≈ 18 % of the swarm's flight). The ids
/// are the same either way (the prediction only returns the id the table holds for the string).
#[derive(Debug, Clone, Default)]
pub struct Interner {
    /// String `k` is `text[ends[k-1] .. ends[k]]`: one buffer, so the names a decision asks for
    /// one after the other sit side by side in memory.
    text: String,
    ends: Vec<u32>,
    index: HashMap<Box<str>, u32>,
    /// Per id, the id interned right after it last time (`NO_NEXT`: none yet).
    next: Vec<u32>,
    /// The id returned last.
    last: Option<u32>,
    /// The ids [`Interner::intern_next`] returned since the last [`Interner::begin`] (this
    /// decision's names and words, in order), and those of the decision before.
    seq: Vec<u32>,
    prev_seq: Vec<u32>,
}

const NO_NEXT: u32 = u32::MAX;

impl Interner {
    pub fn intern(&mut self, s: &str) -> u32 {
        if let Some(l) = self.last {
            let guess = self.next[l as usize];
            if guess != NO_NEXT && self.bytes(guess) == s.as_bytes() {
                self.last = Some(guess);
                return guess;
            }
        }
        let id = match self.index.get(s) {
            Some(&id) => id,
            None => {
                let id = u32::try_from(self.ends.len()).expect("fewer than 2³² distinct strings");
                self.text.push_str(s);
                self.ends
                    .push(u32::try_from(self.text.len()).expect("interned text under 4 GiB"));
                self.index.insert(s.into(), id);
                self.next.push(NO_NEXT);
                id
            }
        };
        if let Some(l) = self.last {
            self.next[l as usize] = id;
        }
        self.last = Some(id);
        id
    }
    /// Start a new sequence of [`Interner::intern_next`] calls (one decision's).
    pub fn begin(&mut self) {
        std::mem::swap(&mut self.seq, &mut self.prev_seq);
        self.seq.clear();
    }
    /// [`Interner::intern`], predicted first by position: the `k`-th call since
    /// [`Interner::begin`] is guessed to be the string the `k`-th call of the sequence before
    /// asked for. A decision names its state, factors and words in one order, but a word
    /// ("YES", "no", "none") recurs at several places of it, so the successor guess of
    /// [`Interner::intern`] misses after every word it shares; the position does not (issue 16:
    /// the misses' hash lookups were ≈ 14 % of the 1000-vehicle swarm's flight). The id is
    /// the same either way.
    pub fn intern_next(&mut self, s: &str) -> u32 {
        let k = self.seq.len();
        let id = match self.prev_seq.get(k) {
            Some(&g) if self.bytes(g) == s.as_bytes() => {
                self.last = Some(g);
                g
            }
            _ => self.intern(s),
        };
        self.seq.push(id);
        id
    }
    /// String `id`'s bytes (no char-boundary check: the ends are those of whole strings).
    fn bytes(&self, id: u32) -> &[u8] {
        let k = id as usize;
        let from = if k == 0 { 0 } else { self.ends[k - 1] as usize };
        &self.text.as_bytes()[from..self.ends[k] as usize]
    }
    pub fn get(&self, id: u32) -> &str {
        let k = id as usize;
        let from = if k == 0 { 0 } else { self.ends[k - 1] as usize };
        &self.text[from..self.ends[k] as usize]
    }
    /// How many distinct strings.
    pub fn len(&self) -> usize {
        self.ends.len()
    }
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }
    fn heap_bytes(&self) -> usize {
        // The map's table: a key, a value and one control byte per bucket (hashbrown's layout),
        // plus its own copy of every key.
        self.text.capacity()
            + 4 * (self.ends.capacity()
                + self.next.capacity()
                + self.seq.capacity()
                + self.prev_seq.capacity())
            + self.index.capacity() * (size_of::<(Box<str>, u32)>() + 1)
            + self.text.len()
    }
    fn shrink_to_fit(&mut self) {
        self.text.shrink_to_fit();
        self.ends.shrink_to_fit();
        self.index.shrink_to_fit();
        self.next.shrink_to_fit();
        self.seq = Vec::new();
        self.prev_seq = Vec::new();
    }
}

/// A float column a reader may share: the checker takes the position columns by reference count
/// (issue 16: "lets the checker read positions without copying"). Writing while shared copies
/// the column first (`Arc::make_mut`), so a shared reader never sees a later row; in a flight
/// the columns are written before anything shares them, so no copy is made.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SharedCol(Arc<Vec<f64>>);

impl SharedCol {
    fn push(&mut self, v: f64) {
        Arc::make_mut(&mut self.0).push(v)
    }
    fn reserve(&mut self, n: usize) {
        Arc::make_mut(&mut self.0).reserve(n)
    }
    fn truncate(&mut self, n: usize) {
        if n < self.0.len() {
            Arc::make_mut(&mut self.0).truncate(n)
        }
    }
    fn shrink_to_fit(&mut self) {
        if self.0.capacity() > self.0.len() {
            Arc::make_mut(&mut self.0).shrink_to_fit()
        }
    }
    fn capacity(&self) -> usize {
        self.0.capacity()
    }
    /// The column, shared (no copy).
    pub fn shared(&self) -> Arc<Vec<f64>> {
        Arc::clone(&self.0)
    }
}

impl std::ops::Deref for SharedCol {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

const NO_STATE: u32 = u32::MAX;

/// The samples of one entity, column-wise. Read a row with [`Samples::get`] / [`Samples::at`] /
/// [`Samples::iter`] (a [`SampleRef`] by value), or a whole position column as a slice
/// ([`Samples::ts`], [`Samples::xs`], [`Samples::ys`]).
#[derive(Debug, Clone, Default)]
pub struct Samples {
    t: SharedCol,
    x: SharedCol,
    y: SharedCol,
    z: OptCol,
    heading: FloatCol,
    speed: FloatCol,
    heading_cmd: OptCol,
    speed_cmd: OptCol,
    ptem: FloatCol,
    region: Col<Region>,
    /// Id into `states`, or `NO_STATE`.
    state: Col<u32>,
    states: Interner,
    target_est_x: OptCol,
    target_est_y: OptCol,
}

/// One sample read from [`Samples`]: the fields of [`Sample`] by value, the state borrowed.
///
/// A copy, not a view: assigning to a field changes this value only, never the trajectory
/// (`Samples` is written by `push` and `truncate` alone). The fields stay public so that the
/// checker and the outputs read them as they read [`Sample`]'s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleRef<'a> {
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: Option<f64>,
    pub heading_rad: f64,
    pub speed_mps: f64,
    pub heading_cmd_rad: Option<f64>,
    pub speed_cmd_mps: Option<f64>,
    pub ptem_per_km2: f64,
    pub region: Region,
    pub state: Option<&'a str>,
    pub target_est_x_m: Option<f64>,
    pub target_est_y_m: Option<f64>,
}

impl SampleRef<'_> {
    /// The owned row.
    pub fn to_sample(&self) -> Sample {
        Sample {
            t_s: self.t_s,
            x_m: self.x_m,
            y_m: self.y_m,
            z_m: self.z_m,
            heading_rad: self.heading_rad,
            speed_mps: self.speed_mps,
            heading_cmd_rad: self.heading_cmd_rad,
            speed_cmd_mps: self.speed_cmd_mps,
            ptem_per_km2: self.ptem_per_km2,
            region: self.region,
            state: self.state.map(String::from),
            target_est_x_m: self.target_est_x_m,
            target_est_y_m: self.target_est_y_m,
        }
    }
}

impl Sample {
    /// The row borrowed as a [`SampleRef`].
    pub fn view(&self) -> SampleRef<'_> {
        SampleRef {
            t_s: self.t_s,
            x_m: self.x_m,
            y_m: self.y_m,
            z_m: self.z_m,
            heading_rad: self.heading_rad,
            speed_mps: self.speed_mps,
            heading_cmd_rad: self.heading_cmd_rad,
            speed_cmd_mps: self.speed_cmd_mps,
            ptem_per_km2: self.ptem_per_km2,
            region: self.region,
            state: self.state.as_deref(),
            target_est_x_m: self.target_est_x_m,
            target_est_y_m: self.target_est_y_m,
        }
    }
}

impl Samples {
    pub fn new() -> Samples {
        Samples::default()
    }
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Append a row (the state is interned: no allocation once it has been seen).
    pub fn push_ref(&mut self, s: SampleRef<'_>) {
        self.t.push(s.t_s);
        self.x.push(s.x_m);
        self.y.push(s.y_m);
        self.z.push(s.z_m);
        self.heading.push(s.heading_rad);
        self.speed.push(s.speed_mps);
        self.heading_cmd.push(s.heading_cmd_rad);
        self.speed_cmd.push(s.speed_cmd_mps);
        self.ptem.push(s.ptem_per_km2);
        self.region.push(s.region);
        let id = s.state.map_or(NO_STATE, |st| self.states.intern(st));
        self.state.push(id);
        self.target_est_x.push(s.target_est_x_m);
        self.target_est_y.push(s.target_est_y_m);
    }
    pub fn push(&mut self, s: Sample) {
        self.push_ref(s.view())
    }
    /// Room for `n` more rows in every column that stores one value per row.
    pub fn reserve(&mut self, n: usize) {
        self.t.reserve(n);
        self.x.reserve(n);
        self.y.reserve(n);
        self.z.reserve(n);
        self.heading.0.reserve(n);
        self.speed.0.reserve(n);
        self.heading_cmd.reserve(n);
        self.speed_cmd.reserve(n);
        self.ptem.0.reserve(n);
        self.region.reserve(n);
        self.state.reserve(n);
        self.target_est_x.reserve(n);
        self.target_est_y.reserve(n);
    }
    /// Remove every row (the interned states stay).
    pub fn clear(&mut self) {
        self.truncate(0);
    }
    /// Keep the first `n` rows.
    pub fn truncate(&mut self, n: usize) {
        self.t.truncate(n);
        self.x.truncate(n);
        self.y.truncate(n);
        self.z.truncate(n);
        self.heading.0.truncate(n);
        self.speed.0.truncate(n);
        self.heading_cmd.truncate(n);
        self.speed_cmd.truncate(n);
        self.ptem.0.truncate(n);
        self.region.truncate(n);
        self.state.truncate(n);
        self.target_est_x.truncate(n);
        self.target_est_y.truncate(n);
    }
    pub fn shrink_to_fit(&mut self) {
        self.t.shrink_to_fit();
        self.x.shrink_to_fit();
        self.y.shrink_to_fit();
        self.z.shrink_to_fit();
        self.heading.0.shrink_to_fit();
        self.speed.0.shrink_to_fit();
        self.heading_cmd.shrink_to_fit();
        self.speed_cmd.shrink_to_fit();
        self.ptem.0.shrink_to_fit();
        self.region.shrink_to_fit();
        self.state.shrink_to_fit();
        self.states.shrink_to_fit();
        self.target_est_x.shrink_to_fit();
        self.target_est_y.shrink_to_fit();
    }
    /// Bytes these columns hold on the heap, from capacities (what was asked of the allocator).
    pub fn heap_bytes(&self) -> usize {
        8 * (self.t.capacity() + self.x.capacity() + self.y.capacity())
            + self.z.heap_bytes()
            + self.heading.0.heap_bytes()
            + self.speed.0.heap_bytes()
            + self.heading_cmd.heap_bytes()
            + self.speed_cmd.heap_bytes()
            + self.ptem.0.heap_bytes()
            + self.region.heap_bytes()
            + self.state.heap_bytes()
            + self.states.heap_bytes()
            + self.target_est_x.heap_bytes()
            + self.target_est_y.heap_bytes()
    }
    /// Row `i`, if there is one.
    pub fn get(&self, i: usize) -> Option<SampleRef<'_>> {
        (i < self.len()).then(|| self.row(i))
    }
    /// Row `i`; panics past the end, like slice indexing.
    #[track_caller]
    pub fn at(&self, i: usize) -> SampleRef<'_> {
        assert!(i < self.len(), "sample {i} of {}", self.len());
        self.row(i)
    }
    fn row(&self, i: usize) -> SampleRef<'_> {
        let st = self.state.get(i);
        SampleRef {
            t_s: self.t[i],
            x_m: self.x[i],
            y_m: self.y[i],
            z_m: self.z.get(i),
            heading_rad: self.heading.get(i),
            speed_mps: self.speed.get(i),
            heading_cmd_rad: self.heading_cmd.get(i),
            speed_cmd_mps: self.speed_cmd.get(i),
            ptem_per_km2: self.ptem.get(i),
            region: self.region.get(i),
            state: (st != NO_STATE).then(|| self.states.get(st)),
            target_est_x_m: self.target_est_x.get(i),
            target_est_y_m: self.target_est_y.get(i),
        }
    }
    pub fn first(&self) -> Option<SampleRef<'_>> {
        self.get(0)
    }
    pub fn last(&self) -> Option<SampleRef<'_>> {
        self.len().checked_sub(1).map(|i| self.row(i))
    }
    pub fn iter(&self) -> SamplesIter<'_> {
        RowIter::new(self, self.len())
    }
    /// Times, s (the `t_s` column).
    pub fn ts(&self) -> &[f64] {
        &self.t
    }
    /// East positions, m (the `x_m` column).
    pub fn xs(&self) -> &[f64] {
        &self.x
    }
    /// North positions, m (the `y_m` column).
    pub fn ys(&self) -> &[f64] {
        &self.y
    }
    /// The `t_s`, `x_m` and `y_m` columns shared by reference count, for a reader that keeps them
    /// (the checker's tracks): no copy.
    pub fn shared_txy(&self) -> [Arc<Vec<f64>>; 3] {
        [self.t.shared(), self.x.shared(), self.y.shared()]
    }
    /// The rows as owned [`Sample`]s (the form before issue 16).
    pub fn to_vec(&self) -> Vec<Sample> {
        self.iter().map(|s| s.to_sample()).collect()
    }
    /// The distinct states recorded, in first-seen order.
    pub fn states(&self) -> &Interner {
        &self.states
    }
}

/// A table read row by row by index ([`Samples`], [`Decisions`]), so that one iterator serves
/// both.
pub trait Rows {
    type Row<'a>
    where
        Self: 'a;
    fn row_at(&self, i: usize) -> Self::Row<'_>;
}

impl Rows for Samples {
    type Row<'a> = SampleRef<'a>;
    fn row_at(&self, i: usize) -> SampleRef<'_> {
        self.row(i)
    }
}

impl Rows for Decisions {
    type Row<'a> = DecisionRef<'a>;
    fn row_at(&self, i: usize) -> DecisionRef<'_> {
        self.row(i)
    }
}

/// The rows `i..end` of a [`Rows`] table in order.
#[derive(Debug)]
pub struct RowIter<'a, T> {
    t: &'a T,
    i: usize,
    end: usize,
}

impl<'a, T> RowIter<'a, T> {
    fn new(t: &'a T, end: usize) -> Self {
        RowIter { t, i: 0, end }
    }
}

impl<T> Clone for RowIter<'_, T> {
    fn clone(&self) -> Self {
        RowIter { ..*self }
    }
}

impl<'a, T: Rows> Iterator for RowIter<'a, T> {
    type Item = T::Row<'a>;
    fn next(&mut self) -> Option<T::Row<'a>> {
        (self.i < self.end).then(|| {
            self.i += 1;
            self.t.row_at(self.i - 1)
        })
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.end - self.i;
        (n, Some(n))
    }
    fn nth(&mut self, n: usize) -> Option<T::Row<'a>> {
        self.i = self.i.saturating_add(n).min(self.end);
        self.next()
    }
}

impl<T: Rows> DoubleEndedIterator for RowIter<'_, T> {
    fn next_back(&mut self) -> Option<Self::Item> {
        (self.i < self.end).then(|| {
            self.end -= 1;
            self.t.row_at(self.end)
        })
    }
}

impl<T: Rows> ExactSizeIterator for RowIter<'_, T> {}

/// The rows of [`Samples`] in order.
pub type SamplesIter<'a> = RowIter<'a, Samples>;
/// The decisions of [`Decisions`] in order.
pub type DecisionsIter<'a> = RowIter<'a, Decisions>;

impl<'a> IntoIterator for &'a Samples {
    type Item = SampleRef<'a>;
    type IntoIter = SamplesIter<'a>;
    fn into_iter(self) -> SamplesIter<'a> {
        self.iter()
    }
}

impl FromIterator<Sample> for Samples {
    fn from_iter<I: IntoIterator<Item = Sample>>(iter: I) -> Samples {
        let mut s = Samples::new();
        s.extend(iter);
        s
    }
}

impl Extend<Sample> for Samples {
    fn extend<I: IntoIterator<Item = Sample>>(&mut self, iter: I) {
        for x in iter {
            self.push(x);
        }
    }
}

impl<'a> FromIterator<SampleRef<'a>> for Samples {
    fn from_iter<I: IntoIterator<Item = SampleRef<'a>>>(iter: I) -> Samples {
        let mut s = Samples::new();
        for x in iter {
            s.push_ref(x);
        }
        s
    }
}

impl From<Vec<Sample>> for Samples {
    fn from(v: Vec<Sample>) -> Samples {
        let mut s = Samples::new();
        s.reserve(v.len());
        s.extend(v);
        s
    }
}

impl PartialEq for Samples {
    /// Row by row, as `Vec<Sample>` compared (floats by `==`).
    fn eq(&self, other: &Samples) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl Serialize for Samples {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_seq(self.iter())
    }
}

impl<'de> Deserialize<'de> for Samples {
    fn deserialize<D: Deserializer<'de>>(de: D) -> Result<Samples, D::Error> {
        Vec::<Sample>::deserialize(de).map(Samples::from)
    }
}

/// The guidance decisions of one entity, column-wise. States and factor names are interned, and
/// so is each decision's list of factor names (its "schema": a strategy gives the same names in
/// the same order at most updates). The factor values are stored as what they are
/// ([`FactorValue`]): their numbers in one `f64` column, and per value a rule id byte in one
/// byte buffer, followed there by a list's count, an integer, a ratio, the id of an interned word
/// or inline text; the text is made only when a value is read as text.
#[derive(Debug, Clone, Default)]
pub struct Decisions {
    t: Vec<f64>,
    heading_cmd: Vec<f64>,
    speed_cmd: Vec<f64>,
    state: Vec<u32>,
    schema: Vec<u32>,
    /// Decision `i`'s values are `text[text_end[i-1] .. text_end[i]]` (rule ids and payloads)
    /// with the numbers `nums[num_end[i-1] .. num_end[i]]`.
    text_end: Vec<u32>,
    text: Vec<u8>,
    num_end: Vec<u32>,
    nums: Vec<f64>,
    names: Interner,
    schemas: Schemas,
    /// What [`Decisions::push_update`] remembers of the updates before.
    recent: Recent,
    /// Rows announced by [`Decisions::reserve`]: the first row's text and numbers, times this,
    /// are reserved when it is stored.
    rows_hint: usize,
}

/// The `&'static str`s of the last updates [`Decisions::push_update`] stored, with their ids:
/// an update naming the very same strings (the same addresses and lengths, so the same bytes:
/// a `&'static str` never changes) is stored without reading the name table.
#[derive(Debug, Clone, Default)]
struct Recent {
    /// The last few factor-name lists and their schema ids, the latest first (a strategy's
    /// optional factors make it alternate between a few lists).
    schemas: Vec<(Vec<&'static str>, u32)>,
    /// The words of the last update, in order, with their ids.
    words: Vec<(&'static str, u32)>,
    /// This update's word ids, in order (scratch).
    word_ids: Vec<u32>,
    /// The last update's state id.
    state: Option<u32>,
}

impl Recent {
    fn heap_bytes(&self) -> usize {
        let names: usize = self.schemas.iter().map(|(n, _)| n.capacity()).sum();
        self.schemas.capacity() * size_of::<(Vec<&str>, u32)>()
            + names * size_of::<&str>()
            + self.words.capacity() * size_of::<(&str, u32)>()
            + 4 * self.word_ids.capacity()
    }
}

/// How many factor-name lists [`Recent`] keeps.
const RECENT_SCHEMAS: usize = 4;

/// Lists of name ids, interned in first-seen order.
#[derive(Debug, Clone, Default)]
struct Schemas {
    ids: Vec<u32>,
    /// Schema `k` is `ids[ends[k-1] .. ends[k]]`.
    ends: Vec<u32>,
    index: HashMap<Box<[u32]>, u32>,
    scratch: Vec<u32>,
    /// The id returned last: a strategy's next decision usually has the same list, found by
    /// one comparison without hashing (see [`Interner`]).
    last: Option<u32>,
}

impl Schemas {
    /// The id of the schema in `self.scratch`.
    fn intern_scratch(&mut self) -> u32 {
        if let Some(l) = self.last
            && self.get(l) == &self.scratch[..]
        {
            return l;
        }
        let id = self.intern_scratch_hashed();
        self.last = Some(id);
        id
    }
    fn intern_scratch_hashed(&mut self) -> u32 {
        if let Some(&id) = self.index.get(&self.scratch[..]) {
            return id;
        }
        let id = u32::try_from(self.ends.len()).expect("fewer than 2³² factor lists");
        self.ids.extend_from_slice(&self.scratch);
        self.ends
            .push(u32::try_from(self.ids.len()).expect("fewer than 2³² factor names"));
        self.index.insert(self.scratch.as_slice().into(), id);
        id
    }
    fn get(&self, k: u32) -> &[u32] {
        let k = k as usize;
        let from = if k == 0 { 0 } else { self.ends[k - 1] as usize };
        &self.ids[from..self.ends[k] as usize]
    }
    fn heap_bytes(&self) -> usize {
        4 * (self.ids.capacity() + self.ends.capacity() + self.scratch.capacity())
            + self.index.capacity() * (size_of::<(Box<[u32]>, u32)>() + 1)
            + 4 * self.ids.len()
    }
    fn shrink_to_fit(&mut self) {
        self.ids.shrink_to_fit();
        self.ends.shrink_to_fit();
        self.index.shrink_to_fit();
        self.scratch = Vec::new();
    }
}

/// One decision read from [`Decisions`].
#[derive(Debug, Clone, Copy, Serialize)]
pub struct DecisionRef<'a> {
    pub t_s: f64,
    pub state: &'a str,
    /// (factor, value) pairs in the order the rule evaluated them.
    pub factors: Factors<'a>,
    pub heading_cmd_rad: f64,
    pub speed_cmd_mps: f64,
}

impl PartialEq for DecisionRef<'_> {
    fn eq(&self, o: &DecisionRef<'_>) -> bool {
        self.t_s == o.t_s
            && self.state == o.state
            && self.factors.iter().eq(o.factors.iter())
            && self.heading_cmd_rad == o.heading_cmd_rad
            && self.speed_cmd_mps == o.speed_cmd_mps
    }
}

impl DecisionRef<'_> {
    /// The owned decision.
    pub fn to_decision(&self) -> Decision {
        Decision {
            t_s: self.t_s,
            state: self.state.into(),
            factors: self
                .factors
                .iter()
                .map(|(k, v)| (k.into(), v.into()))
                .collect(),
            heading_cmd_rad: self.heading_cmd_rad,
            speed_cmd_mps: self.speed_cmd_mps,
        }
    }
}

/// The (factor, value) pairs of one decision.
#[derive(Debug, Clone, Copy)]
pub struct Factors<'a> {
    names: &'a Interner,
    schema: &'a [u32],
    text: &'a [u8],
    nums: &'a [f64],
}

/// The (factor, value) pairs of one decision, in order, the values as stored
/// ([`FactorValue`]: numbers with their rule, or text).
#[derive(Debug, Clone)]
pub struct FactorValues<'a> {
    names: &'a Interner,
    schema: std::slice::Iter<'a, u32>,
    text: &'a [u8],
    nums: &'a [f64],
}

impl<'a> Iterator for FactorValues<'a> {
    type Item = (&'a str, FactorValue<'a>);
    fn next(&mut self) -> Option<(&'a str, FactorValue<'a>)> {
        let &id = self.schema.next()?;
        let names = self.names;
        let v = factor::decode(&mut self.text, &mut self.nums, |k| names.get(k));
        Some((names.get(id), v))
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.schema.size_hint()
    }
}

impl ExactSizeIterator for FactorValues<'_> {}

/// The (factor, value) pairs of one decision, in order, the values as text (borrowed where they
/// are stored as text, printed by their rule where they are numbers).
#[derive(Debug, Clone)]
pub struct FactorsIter<'a>(FactorValues<'a>);

impl<'a> Iterator for FactorsIter<'a> {
    type Item = (&'a str, Cow<'a, str>);
    fn next(&mut self) -> Option<(&'a str, Cow<'a, str>)> {
        let (k, v) = self.0.next()?;
        let v = match v {
            FactorValue::Text(s) => s,
            v => Cow::Owned(v.to_string()),
        };
        Some((k, v))
    }
    fn size_hint(&self) -> (usize, Option<usize>) {
        self.0.size_hint()
    }
}

impl ExactSizeIterator for FactorsIter<'_> {}

impl<'a> Factors<'a> {
    pub fn len(&self) -> usize {
        self.schema.len()
    }
    pub fn is_empty(&self) -> bool {
        self.schema.is_empty()
    }
    /// Pair `k`, the value as text; panics past the end.
    #[track_caller]
    pub fn at(&self, k: usize) -> (&'a str, Cow<'a, str>) {
        assert!(k < self.len(), "factor {k} of {}", self.len());
        self.iter().nth(k).expect("k < len")
    }
    /// The pairs, values as text.
    pub fn iter(&self) -> FactorsIter<'a> {
        FactorsIter(self.values())
    }
    /// The pairs, values as stored (numbers with their rule, or text).
    pub fn values(&self) -> FactorValues<'a> {
        FactorValues {
            names: self.names,
            schema: self.schema.iter(),
            text: self.text,
            nums: self.nums,
        }
    }
    /// The value of the first factor named `name`, as text.
    pub fn get(&self, name: &str) -> Option<Cow<'a, str>> {
        self.iter().find(|(k, _)| *k == name).map(|(_, v)| v)
    }
    /// The value of the first factor named `name`, as stored.
    pub fn value(&self, name: &str) -> Option<FactorValue<'a>> {
        self.values().find(|(k, _)| *k == name).map(|(_, v)| v)
    }
}

impl<'a> IntoIterator for Factors<'a> {
    type Item = (&'a str, Cow<'a, str>);
    type IntoIter = FactorsIter<'a>;
    fn into_iter(self) -> FactorsIter<'a> {
        self.iter()
    }
}

impl Serialize for Factors<'_> {
    /// As the `Vec<(String, String)>` it replaced: an array of two-element arrays (a number's
    /// text printed straight into the output).
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_seq(self.values())
    }
}

impl Decisions {
    pub fn new() -> Decisions {
        Decisions::default()
    }
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Remove every decision (the interned names stay).
    pub fn clear(&mut self) {
        self.t.clear();
        self.heading_cmd.clear();
        self.speed_cmd.clear();
        self.state.clear();
        self.schema.clear();
        self.text_end.clear();
        self.text.clear();
        self.num_end.clear();
        self.nums.clear();
    }
    /// Append a decision given by parts, the factor values as text (kept as text, inline).
    pub fn push_parts<'s>(
        &mut self,
        t_s: f64,
        state: &str,
        factors: impl IntoIterator<Item = (&'s str, &'s str)>,
        heading_cmd_rad: f64,
        speed_cmd_mps: f64,
    ) {
        self.push_with(
            t_s,
            state,
            factors
                .into_iter()
                .map(|(k, v)| (k, FactorValue::Text(Cow::Borrowed(v)))),
            heading_cmd_rad,
            speed_cmd_mps,
            false,
        )
    }
    /// Append a guidance update's decision, the factor values as the numbers they are
    /// ([`FactorValue`]); borrowed words (the engine's `&'static str`s) are interned, owned text
    /// is kept inline.
    pub fn push_values<'s>(
        &mut self,
        t_s: f64,
        state: &str,
        factors: impl IntoIterator<Item = (&'s str, FactorValue<'s>)>,
        heading_cmd_rad: f64,
        speed_cmd_mps: f64,
    ) {
        self.push_with(t_s, state, factors, heading_cmd_rad, speed_cmd_mps, true)
    }
    /// [`Decisions::push_values`] of a strategy's update: its factor names and words are the
    /// engine's `&'static str`s, so a list of the same names as one of the last updates' (compared
    /// by address and length) reuses that schema, and a word at the same place as in the last
    /// update reuses its id, without interning or comparing a byte of the name table (issue 16:
    /// with 1000 vehicles each vehicle's table is out of the cache at its next update, and the
    /// names' lookups were ≈ 14 % of the swarm's flight). The stored decision, and every id, is
    /// the same as [`Decisions::push_values`] stores: only strings that already have an id are
    /// skipped, and the others are interned in the order they come.
    pub fn push_update(
        &mut self,
        t_s: f64,
        state: &str,
        factors: Vec<(&'static str, FactorValue<'static>)>,
        heading_cmd_rad: f64,
        speed_cmd_mps: f64,
    ) {
        let same = |names: &[&'static str]| {
            names.len() == factors.len()
                && names
                    .iter()
                    .zip(&factors)
                    .all(|(a, (b, _))| std::ptr::eq(*a, *b))
        };
        let Some(k) = self.recent.schemas.iter().position(|(n, _)| same(n)) else {
            let mut names = match self.recent.schemas.len() {
                RECENT_SCHEMAS => self
                    .recent
                    .schemas
                    .pop()
                    .map(|(n, _)| n)
                    .unwrap_or_default(),
                _ => Vec::new(),
            };
            names.clear();
            names.extend(factors.iter().map(|(k, _)| *k));
            self.push_values(t_s, state, factors, heading_cmd_rad, speed_cmd_mps);
            let schema = *self.schema.last().expect("a decision was just pushed");
            self.reserve_after_first();
            self.recent.schemas.insert(0, (names, schema));
            self.recent.words.clear();
            self.recent.state = None;
            return;
        };
        self.recent.schemas[..=k].rotate_right(1);
        let schema = self.recent.schemas[0].1;
        self.t.push(t_s);
        self.heading_cmd.push(heading_cmd_rad);
        self.speed_cmd.push(speed_cmd_mps);
        // The state first, then the words in order: the order `push_values` interns them in
        // (every name already has an id).
        let id = match self.recent.state {
            Some(id) if self.names.bytes(id) == state.as_bytes() => id,
            _ => self.names.intern(state),
        };
        self.recent.state = Some(id);
        self.state.push(id);
        let recent = &mut self.recent;
        recent.word_ids.clear();
        let mut n = 0;
        for (_, v) in &factors {
            if let FactorValue::Text(Cow::Borrowed(w)) = v {
                let id = match recent.words.get(n) {
                    Some(&(r, id)) if std::ptr::eq(r, *w) => id,
                    _ => {
                        let id = self.names.intern(w);
                        match recent.words.get_mut(n) {
                            Some(r) => *r = (w, id),
                            None => recent.words.push((w, id)),
                        }
                        id
                    }
                };
                recent.word_ids.push(id);
                n += 1;
            }
        }
        let mut ids = recent.word_ids.iter();
        let mut intern = |_: &str| *ids.next().expect("one id per borrowed word");
        for (_, v) in &factors {
            factor::encode(v, &mut self.text, &mut self.nums, Some(&mut intern));
        }
        self.end_row(schema);
    }
    /// Close the row being pushed: its schema and where its text and numbers end.
    fn end_row(&mut self, schema: u32) {
        self.schema.push(schema);
        self.text_end
            .push(u32::try_from(self.text.len()).expect("factor text under 4 GiB"));
        self.num_end
            .push(u32::try_from(self.nums.len()).expect("fewer than 2³² factor numbers"));
    }
    /// Room for `n` more decisions in the columns of one value per decision; the first
    /// decision stored after this also reserves its text and numbers `n` times over (a
    /// strategy's decisions are about the same size). Capacity only: what is stored is the
    /// same, and [`Decisions::shrink_to_fit`] returns what was not used.
    pub fn reserve(&mut self, n: usize) {
        self.t.reserve(n);
        self.heading_cmd.reserve(n);
        self.speed_cmd.reserve(n);
        self.state.reserve(n);
        self.schema.reserve(n);
        self.text_end.reserve(n);
        self.num_end.reserve(n);
        self.rows_hint = n;
    }
    /// The reservation of [`Decisions::reserve`] for the text and numbers, once the first row
    /// is stored.
    fn reserve_after_first(&mut self) {
        if self.rows_hint > 1 && self.t.len() == 1 {
            let n = self.rows_hint - 1;
            self.text.reserve(self.text.len() * n);
            self.nums.reserve(self.nums.len() * n);
            self.rows_hint = 0;
        }
    }
    fn push_with<'s>(
        &mut self,
        t_s: f64,
        state: &str,
        factors: impl IntoIterator<Item = (&'s str, FactorValue<'s>)>,
        heading_cmd_rad: f64,
        speed_cmd_mps: f64,
        intern_words: bool,
    ) {
        self.t.push(t_s);
        self.heading_cmd.push(heading_cmd_rad);
        self.speed_cmd.push(speed_cmd_mps);
        self.names.begin();
        let id = self.names.intern_next(state);
        self.state.push(id);
        self.schemas.scratch.clear();
        for (k, v) in factors {
            let id = self.names.intern_next(k);
            self.schemas.scratch.push(id);
            let names = &mut self.names;
            let mut intern = |s: &str| names.intern_next(s);
            factor::encode(
                &v,
                &mut self.text,
                &mut self.nums,
                intern_words.then_some(&mut intern as &mut dyn FnMut(&str) -> u32),
            );
        }
        let schema = self.schemas.intern_scratch();
        self.end_row(schema);
    }
    pub fn push(&mut self, d: Decision) {
        self.push_parts(
            d.t_s,
            &d.state,
            d.factors.iter().map(|(k, v)| (k.as_str(), v.as_str())),
            d.heading_cmd_rad,
            d.speed_cmd_mps,
        )
    }
    fn row(&self, i: usize) -> DecisionRef<'_> {
        let (from, num_from) = if i == 0 {
            (0, 0)
        } else {
            (self.text_end[i - 1] as usize, self.num_end[i - 1] as usize)
        };
        DecisionRef {
            t_s: self.t[i],
            state: self.names.get(self.state[i]),
            factors: Factors {
                names: &self.names,
                schema: self.schemas.get(self.schema[i]),
                text: &self.text[from..self.text_end[i] as usize],
                nums: &self.nums[num_from..self.num_end[i] as usize],
            },
            heading_cmd_rad: self.heading_cmd[i],
            speed_cmd_mps: self.speed_cmd[i],
        }
    }
    pub fn get(&self, i: usize) -> Option<DecisionRef<'_>> {
        (i < self.len()).then(|| self.row(i))
    }
    /// Decision `i`; panics past the end, like slice indexing.
    #[track_caller]
    pub fn at(&self, i: usize) -> DecisionRef<'_> {
        assert!(i < self.len(), "decision {i} of {}", self.len());
        self.row(i)
    }
    pub fn first(&self) -> Option<DecisionRef<'_>> {
        self.get(0)
    }
    pub fn last(&self) -> Option<DecisionRef<'_>> {
        self.len().checked_sub(1).map(|i| self.row(i))
    }
    pub fn iter(&self) -> DecisionsIter<'_> {
        RowIter::new(self, self.len())
    }
    /// Times, s.
    pub fn ts(&self) -> &[f64] {
        &self.t
    }
    /// The decisions as owned [`Decision`]s (the form before issue 16).
    pub fn to_vec(&self) -> Vec<Decision> {
        self.iter().map(|d| d.to_decision()).collect()
    }
    pub fn shrink_to_fit(&mut self) {
        self.t.shrink_to_fit();
        self.heading_cmd.shrink_to_fit();
        self.speed_cmd.shrink_to_fit();
        self.state.shrink_to_fit();
        self.schema.shrink_to_fit();
        self.text_end.shrink_to_fit();
        self.text.shrink_to_fit();
        self.num_end.shrink_to_fit();
        self.nums.shrink_to_fit();
        self.names.shrink_to_fit();
        self.schemas.shrink_to_fit();
        self.recent = Recent::default();
    }
    /// Bytes held on the heap, from capacities.
    pub fn heap_bytes(&self) -> usize {
        8 * (self.t.capacity()
            + self.heading_cmd.capacity()
            + self.speed_cmd.capacity()
            + self.nums.capacity())
            + 4 * (self.state.capacity()
                + self.schema.capacity()
                + self.text_end.capacity()
                + self.num_end.capacity())
            + self.text.capacity()
            + self.names.heap_bytes()
            + self.schemas.heap_bytes()
            + self.recent.heap_bytes()
    }
}

impl<'a> IntoIterator for &'a Decisions {
    type Item = DecisionRef<'a>;
    type IntoIter = DecisionsIter<'a>;
    fn into_iter(self) -> DecisionsIter<'a> {
        self.iter()
    }
}

impl FromIterator<Decision> for Decisions {
    fn from_iter<I: IntoIterator<Item = Decision>>(iter: I) -> Decisions {
        let mut d = Decisions::new();
        for x in iter {
            d.push(x);
        }
        d
    }
}

impl From<Vec<Decision>> for Decisions {
    fn from(v: Vec<Decision>) -> Decisions {
        v.into_iter().collect()
    }
}

impl PartialEq for Decisions {
    fn eq(&self, other: &Decisions) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl Serialize for Decisions {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_seq(self.iter())
    }
}

impl<'de> Deserialize<'de> for Decisions {
    fn deserialize<D: Deserializer<'de>>(de: D) -> Result<Decisions, D::Error> {
        Vec::<Decision>::deserialize(de).map(Decisions::from)
    }
}

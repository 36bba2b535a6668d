//! Serde plumbing for the tolerance file's values: numbers with units checked
//! against their kind *while parsing* (so the YAML parser gives the line and
//! column of a wrong value), fixed-length lists with a kind per component,
//! and maps that keep the file order.

use std::collections::HashMap;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::marker::PhantomData;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

use crate::model::units::{Kind, Quantity, Sign};

/// Deserialises one value of a given kind and sign to SI.
#[derive(Debug, Clone, Copy)]
pub struct KindSeed {
    pub kind: Kind,
    pub sign: Sign,
}

impl KindSeed {
    pub fn new(kind: Kind, sign: Sign) -> KindSeed {
        KindSeed { kind, sign }
    }
    /// Check `q` against the kind and sign; the value in SI.
    pub fn apply(self, q: &Quantity) -> Result<f64, String> {
        self.sign.check(q.si(self.kind)?, &q.text)
    }
}

impl<'de> DeserializeSeed<'de> for KindSeed {
    type Value = f64;
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<f64, D::Error> {
        // The check runs inside the visitor, so the parser marks the value's own line.
        let (_, v) = d.deserialize_any(QuantityVisitor(Some(self)))?;
        Ok(v)
    }
}

/// Reads a number or a string with a unit; checks it against the seed, if any.
struct QuantityVisitor(Option<KindSeed>);

impl QuantityVisitor {
    fn done<E: de::Error>(&self, q: Result<Quantity, String>) -> Result<(Quantity, f64), E> {
        let q = q.map_err(E::custom)?;
        let v = match self.0 {
            Some(seed) => seed.apply(&q).map_err(E::custom)?,
            None => q.number,
        };
        Ok((q, v))
    }
}

impl<'de> Visitor<'de> for QuantityVisitor {
    type Value = (Quantity, f64);
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        match self.0 {
            Some(s) if s.kind == Kind::Dimensionless => write!(f, "a number"),
            Some(s) => write!(
                f,
                "{}: a number (SI) or a string such as `29 um`",
                s.kind.noun()
            ),
            None => write!(f, "a number (SI) or a string such as `29 um`"),
        }
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
        self.done(Quantity::bare(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
        self.done(Quantity::bare(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
        self.done(Quantity::bare(v as f64))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        self.done(Quantity::parse(v))
    }
}

impl<'de> Deserialize<'de> for Quantity {
    /// Any kind: checked later, where the kind is known (e.g. a joint value).
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Quantity, D::Error> {
        d.deserialize_any(QuantityVisitor(None)).map(|(q, _)| q)
    }
}

/// A list of exactly `N` values, component `i` of kind `kinds[i]`.
pub struct ListSeed<'a, const N: usize> {
    pub kinds: [Kind; N],
    pub sign: Sign,
    /// What the list is, for messages: "[RX RY RZ TX TY TZ]".
    pub what: &'a str,
}

impl<'de, const N: usize> DeserializeSeed<'de> for ListSeed<'_, N> {
    type Value = [f64; N];
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<[f64; N], D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de, const N: usize> Visitor<'de> for ListSeed<'_, N> {
    type Value = [f64; N];
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of {N} values {}", self.what)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
        read_list(&mut seq, &self.kinds, self.sign, self.what)
    }
}

/// Read exactly `kinds.len()` values from `seq` (shared by lists and matrix rows).
pub fn read_list<'de, A: SeqAccess<'de>, const N: usize>(
    seq: &mut A,
    kinds: &[Kind; N],
    sign: Sign,
    what: &str,
) -> Result<[f64; N], A::Error> {
    let mut out = [0.0; N];
    for (i, kind) in kinds.iter().enumerate() {
        out[i] = seq
            .next_element_seed(KindSeed::new(*kind, sign))?
            .ok_or_else(|| de::Error::custom(format!("{i} values, expected {N} {what}")))?;
    }
    let mut extra = 0;
    while seq.next_element::<de::IgnoredAny>()?.is_some() {
        extra += 1;
    }
    if extra > 0 {
        return Err(de::Error::custom(format!(
            "{} values, expected {N} {what}",
            N + extra
        )));
    }
    Ok(out)
}

/// Kinds of a screw [RX RY RZ TX TY TZ].
pub const SCREW: [Kind; 6] = [
    Kind::Angle,
    Kind::Angle,
    Kind::Angle,
    Kind::Length,
    Kind::Length,
    Kind::Length,
];
/// Kinds of a stiffness diagonal: 3 angular then 3 linear.
pub const STIFFNESS_DIAGONAL: [Kind; 6] = [
    Kind::AngularStiffness,
    Kind::AngularStiffness,
    Kind::AngularStiffness,
    Kind::LinearStiffness,
    Kind::LinearStiffness,
    Kind::LinearStiffness,
];

/// Kinds of row `i` of a 6 × 6 stiffness [[N·m/rad, N]; [N, N/m]].
pub fn stiffness_row(i: usize) -> [Kind; 6] {
    let mut k = [Kind::Force; 6];
    for (j, kind) in k.iter_mut().enumerate() {
        if i < 3 && j < 3 {
            *kind = Kind::AngularStiffness;
        } else if i >= 3 && j >= 3 {
            *kind = Kind::LinearStiffness;
        }
    }
    k
}

macro_rules! value_fn {
    ($(#[$doc:meta] $name:ident, $opt:ident: $kind:ident, $sign:ident;)*) => {$(
        #[$doc]
        pub fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
            KindSeed::new(Kind::$kind, Sign::$sign).deserialize(d)
        }
        #[$doc]
        pub fn $opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
            KindSeed::new(Kind::$kind, Sign::$sign).deserialize(d).map(Some)
        }
    )*};
}

value_fn! {
    /// A length ≥ 0.
    nonneg_length, opt_nonneg_length: Length, NonNegative;
    /// An angle ≥ 0.
    nonneg_angle, opt_nonneg_angle: Angle, NonNegative;
    /// A length > 0.
    pos_length, opt_pos_length: Length, Positive;
    /// An angle > 0.
    pos_angle, opt_pos_angle: Angle, Positive;
    /// A linear stiffness > 0.
    pos_linear_stiffness, opt_pos_linear_stiffness: LinearStiffness, Positive;
    /// An angular stiffness > 0.
    pos_angular_stiffness, opt_pos_angular_stiffness: AngularStiffness, Positive;
    /// A pressure > 0.
    pos_pressure, opt_pos_pressure: Pressure, Positive;
    /// A pure number ≥ 0.
    nonneg_number, opt_nonneg_number: Dimensionless, NonNegative;
    /// An energy ≥ 0.
    nonneg_energy, opt_nonneg_energy: Energy, NonNegative;
}

/// Three lengths (an `xyz` offset).
pub fn lengths3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let kinds = [Kind::Length; 3];
    ListSeed {
        kinds,
        sign: Sign::Any,
        what: "[x y z]",
    }
    .deserialize(d)
}

/// Three angles (an `rpy` offset).
pub fn angles3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let kinds = [Kind::Angle; 3];
    ListSeed {
        kinds,
        sign: Sign::Any,
        what: "[roll pitch yaw]",
    }
    .deserialize(d)
}

/// A screw [RX RY RZ TX TY TZ], any sign.
pub fn screw<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 6], D::Error> {
    ListSeed {
        kinds: SCREW,
        sign: Sign::Any,
        what: "[RX RY RZ TX TY TZ]",
    }
    .deserialize(d)
}

/// Most entries one map of the tolerance file may have (joints, links, grid
/// axes, initial values): ten times the joints of the largest robots described
/// in URDF, and a bound on the work every later pass does per entry.
pub const MAX_ENTRIES: usize = 100_000;

fn hash_of<K: Hash>(k: &K) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    k.hash(&mut h);
    h.finish()
}

/// A map kept in file order, each key at most once.
#[derive(Debug, Clone)]
pub struct Ordered<K, V>(pub Vec<(K, V)>);

impl<K, V> Default for Ordered<K, V> {
    fn default() -> Self {
        Ordered(Vec::new())
    }
}

impl<'de, K, V> Deserialize<'de> for Ordered<K, V>
where
    K: Deserialize<'de> + PartialEq + Hash + fmt::Debug,
    V: Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V_<K, V>(PhantomData<(K, V)>);
        impl<'de, K, V> Visitor<'de> for V_<K, V>
        where
            K: Deserialize<'de> + PartialEq + Hash + fmt::Debug,
            V: Deserialize<'de>,
        {
            type Value = Ordered<K, V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a map")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(K, V)> = Vec::new();
                // Hashes of the keys so far: a repeat is found in O(1), not by a scan.
                let mut seen: HashMap<u64, Vec<usize>> = HashMap::new();
                while let Some(k) = map.next_key::<K>()? {
                    if out.len() >= MAX_ENTRIES {
                        return Err(de::Error::custom(format!(
                            "more than {MAX_ENTRIES} entries in one map"
                        )));
                    }
                    let slot = seen.entry(hash_of(&k)).or_default();
                    if slot.iter().any(|&i| out[i].0 == k) {
                        return Err(de::Error::custom(format!("key {k:?} appears twice")));
                    }
                    slot.push(out.len());
                    let v = map.next_value()?;
                    out.push((k, v));
                }
                Ok(Ordered(out))
            }
            fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
                Ok(Ordered(Vec::new()))
            }
        }
        d.deserialize_map(V_(PhantomData))
    }
}

/// A count ≥ 1 (`draws: 1000`), at most [`MAX_COUNT`].
pub fn opt_positive_count<'de, D: Deserializer<'de>>(d: D) -> Result<Option<usize>, D::Error> {
    let n = u64::deserialize(d)?;
    if n == 0 || n > MAX_COUNT as u64 {
        return Err(serde::de::Error::custom(format!(
            "expected a count from 1 to {MAX_COUNT}, found {n}"
        )));
    }
    Ok(Some(n as usize))
}

/// The largest count a tolerance file may ask for (draws of a population).
pub const MAX_COUNT: usize = 10_000_000;

/// A name or a list of names (`platform: foot` or `platform: [foot_l, foot_r]`), in
/// file order. A visitor rather than an untagged enum, so a wrong value keeps its line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NameList(pub Vec<String>);

impl<'de> Deserialize<'de> for NameList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V_;
        impl<'de> Visitor<'de> for V_ {
            type Value = NameList;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "a frame name, a pattern, or a list of them")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> Result<NameList, E> {
                Ok(NameList(vec![s.to_string()]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<NameList, A::Error> {
                let mut out = Vec::new();
                while let Some(s) = seq.next_element::<String>()? {
                    if out.len() >= MAX_ENTRIES {
                        return Err(de::Error::custom(format!(
                            "more than {MAX_ENTRIES} names in one list"
                        )));
                    }
                    out.push(s);
                }
                if out.is_empty() {
                    return Err(de::Error::custom("an empty list: name at least one frame"));
                }
                Ok(NameList(out))
            }
        }
        d.deserialize_any(V_)
    }
}
